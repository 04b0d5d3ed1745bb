#!/usr/bin/env bash
# Session 34: the stall probe's final-stop reading on the default, every lot run (reference for yo's).
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
D=docs/results/yield_onset_arm_2026-12-21
for o in 0 1; do
  python bench/stall_probe.py lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --scenario perpendicular \
      --every 2 --offset $o --output $D/stall3_default_perpendicular_offset$o.json > /tmp/stall3_default_$o.log 2>&1 &
done
wait
echo "ALL DONE $(date)"
