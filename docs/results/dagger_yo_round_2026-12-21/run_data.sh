#!/usr/bin/env bash
# Session 35: a lot DAgger round driven by yo-a (session 34's onset-weighted fine-tune, /tmp/pf_yoa), labelled by
# the expert, slot-ahead starts as the default's own round (parking_sag_dagger_ahead2g_bev); then the control's
# four sets plus this round as one set (prereg addendum 19).
set -euo pipefail
cd /work/main
source .venv/bin/activate
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
date -u +"round %T"
parking-dataset record --repo-id lerobot_parkformer/parking_s35_dagger_yo_ahead_bev --episodes 450 \
    --scenarios perpendicular --bev --no-cameras --seed 61000 --start-distance 6.5,8.5 --start-side ahead \
    --dagger /tmp/pf_yoa/checkpoints/last/pretrained_model --dagger-expert-share 0.3 --workers 2 --no-progress
date -u +"combine %T"
parking-dataset combine --repo-id lerobot_parkformer/parking_s35_yo_round_data_bev --overwrite --sources \
    lerobot_parkformer/parking_sag_expert_lot_bev lerobot_parkformer/parking_sag_expert_par_om05_bev \
    lerobot_parkformer/parking_sag_expert_lane_om05_bev lerobot_parkformer/parking_sag_dagger_ahead2g_bev \
    lerobot_parkformer/parking_s35_dagger_yo_ahead_bev
date -u +"done %T"
