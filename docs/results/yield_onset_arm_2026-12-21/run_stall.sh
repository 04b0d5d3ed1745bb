#!/usr/bin/env bash
# Session 34: the stall probe with counterfactual inputs on the lot's timeouts, yo-a against the default (every 2nd run).
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
D=docs/results/yield_onset_arm_2026-12-21
python bench/stall_probe.py /tmp/pf_yoa/checkpoints/last/pretrained_model --scenario perpendicular --every 2 \
    --counterfactuals --output $D/stall_yoa_perpendicular.json > /tmp/stall_yoa.log 2>&1 &
python bench/stall_probe.py lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --scenario perpendicular --every 2 \
    --counterfactuals --output $D/stall_default_perpendicular.json > /tmp/stall_default.log 2>&1 &
wait
echo "ALL DONE $(date)"
