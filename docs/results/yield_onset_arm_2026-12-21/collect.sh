#!/usr/bin/env bash
# Session 34: copy an arm's tables and training logs here, then compare them with the control's four seeds.
# Usage: collect.sh a b [c d]   (arm yo; ARM=bh collect.sh a b for arm bh; D=<folder> ARM=yd for another folder)
set -euo pipefail
cd /work/main
D=${D:-docs/results/yield_onset_arm_2026-12-21}
ARM=${ARM:-yo}
for x in "$@"; do
  cp /tmp/train_$ARM$x.log $D/train_$ARM$x.log
  for sc in perpendicular parallel; do
    gzip -c /tmp/bench_$ARM${x}_$sc/table.json > $D/table_$ARM${x}_$sc.json.gz
    cp /tmp/bench_$ARM${x}_$sc/table.md $D/table_$ARM${x}_$sc.md
  done
done
for sc in perpendicular parallel; do
  A=docs/results/full_aggregate_2026-12-20/table_s26c_$sc.json.gz
  for s in c30b c30c c30d; do A=$A+docs/results/control_seeds_2026-12-21/table_${s}_$sc.json.gz; done
  B=""
  for x in "$@"; do B=${B:+$B+}$D/table_$ARM${x}_$sc.json.gz; done
  .venv/bin/python -m lerobot_parkformer.benchmark.compare $A $B --json $D/compare_control4_vs_$ARM$(printf %s "$@")_$sc.json
done
