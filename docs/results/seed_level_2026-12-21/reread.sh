#!/usr/bin/env bash
# Re-read of earlier pooled claims at the seed level (session 30). Run from the repo root.
# Needs the project venv active (source .venv/bin/activate); about 17 min on one thread under nice beside two fine-tunes.
set -e
R=docs/results; O=$R/seed_level_2026-12-21
DRAWS() { echo "$R/keyframe_dose_2026-12-18/table_om05_$1.json.gz+$R/opening_seeds_table2_2026-12-18/table_om05s_$1.json.gz+$R/full_aggregate_2026-12-20/table_s26c_$1.json.gz"; }
OM() { echo "$R/keyframe_dose_2026-12-18/table_om05_$1.json.gz+$R/opening_seeds_table2_2026-12-18/table_om05s_$1.json.gz"; }
for sc in perpendicular parallel; do
  python -m lerobot_parkformer.benchmark.compare $(OM $sc) $R/soup_keyframe_2026-12-18/table_k1_$sc.json.gz+$R/soup_keyframe_2026-12-18/table_k1s_$sc.json.gz --json $O/compare_om05pair_vs_k1pair_$sc.json > /dev/null
  python -m lerobot_parkformer.benchmark.compare $(OM $sc) $R/full_aggregate_2026-12-20/table_s26a_$sc.json.gz+$R/full_aggregate_2026-12-20/table_s26b_$sc.json.gz --json $O/compare_om05pair_vs_s26pair_$sc.json > /dev/null
  python -m lerobot_parkformer.benchmark.compare $(DRAWS $sc) $R/pedestrian_round_2026-12-20/table_p27a_$sc.json.gz+$R/pedestrian_round_2026-12-20/table_p27b_$sc.json.gz --json $O/compare_draws_vs_p27_$sc.json > /dev/null
  python -m lerobot_parkformer.benchmark.compare $(DRAWS $sc) $R/pedestrian_round_2026-12-20/table_q27a_$sc.json.gz+$R/pedestrian_round_2026-12-20/table_q27b_$sc.json.gz --json $O/compare_draws_vs_q27_$sc.json > /dev/null
done
N=$R/near_slot_round_2026-12-21
python -m lerobot_parkformer.benchmark.compare $(DRAWS perpendicular) $N/table_n29a_perpendicular.json.gz+$N/table_n29b_perpendicular.json.gz+$N/table_n29c_perpendicular.json.gz --json $O/compare_draws_vs_n29abc_perpendicular.json > /dev/null
D=$R/keyframe_dose_2026-12-18; S=$R/soup_keyframe_2026-12-18
python -m lerobot_parkformer.benchmark.compare $D/table_k5_parallel.json.gz+$D/table_k5s_parallel.json.gz $R/fixed_rounds_2026-12-18/table_b1l_parallel.json.gz+$S/table_b1ls_parallel.json.gz --scenario parallel --json $O/compare_k5pair_vs_b1lpair_parallel.json > /dev/null
python -m lerobot_parkformer.benchmark.compare $S/table_k1_parallel.json.gz+$S/table_k1s_parallel.json.gz $R/fixed_rounds_2026-12-18/table_b1l_parallel.json.gz+$S/table_b1ls_parallel.json.gz --scenario parallel --json $O/compare_k1pair_vs_b1lpair_parallel.json > /dev/null
echo done
