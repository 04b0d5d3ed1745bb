#!/usr/bin/env bash
# Session 34: the stall probe (with the new final-stop reading) on yo-a and yo-b, every 2nd lot run, side by side.
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
D=docs/results/yield_onset_arm_2026-12-21
for x in a b; do
  python bench/stall_probe.py /tmp/pf_yo$x/checkpoints/last/pretrained_model --scenario perpendicular --every 2 \
      --counterfactuals --output $D/stall2_yo${x}_perpendicular.json > /tmp/stall2_yo$x.log 2>&1 &
done
wait
echo "ALL DONE $(date)"
