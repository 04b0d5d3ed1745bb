#!/usr/bin/env bash
# Session 35: the stall probe (every 2nd lot run, with the counterfactual inputs) on yd-a, and beside it the
# hold-label probe on the new round and on the default's own slot-ahead round (descriptive, after the interim look).
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
D=docs/results/dagger_yo_round_2026-12-21
python bench/stall_probe.py /tmp/pf_yda/checkpoints/last/pretrained_model --scenario perpendicular --every 2 \
    --counterfactuals --output $D/stall_yda_perpendicular.json > /tmp/stall_yda.log 2>&1 &
for s in parking_s35_dagger_yo_ahead_bev parking_sag_dagger_ahead2g_bev; do
  python bench/hold_labels.py lerobot_parkformer/$s --output $D/hold_labels_$s.json > /tmp/hold_$s.log 2>&1
  echo "hold $s rc=$? $(date)"
done
wait
echo "ALL DONE $(date)"
