#!/usr/bin/env bash
# Session 33: the control's four training sets (parking_s26_default_data_bev), for a later arm if /tmp survives.
set -euo pipefail
cd /work/main
source .venv/bin/activate
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
date -u +"par %T"
parking-dataset record --repo-id lerobot_parkformer/parking_sag_expert_par_om05_bev --episodes 450 \
    --scenarios parallel --bev --no-cameras --action-noise 0.1 --seed 16450 --workers 2 --expert-opening-margin 0.5 --no-progress
date -u +"lane %T"
parking-dataset record --repo-id lerobot_parkformer/parking_sag_expert_lane_om05_bev --episodes 450 --bev \
    --no-cameras --action-noise 0.1 --scenarios parallel --lane-end-prob 0.5 --seed 17000 --workers 2 \
    --expert-opening-margin 0.5 --no-progress
date -u +"ahead %T"
parking-dataset record --repo-id lerobot_parkformer/parking_sag_dagger_ahead2g_bev --episodes 450 \
    --scenarios perpendicular --bev --no-cameras --seed 36000 --start-distance 6.5,8.5 --start-side ahead \
    --dagger lerobot_parkformer/pretrained/parkformer_bev_ahead_cpu --dagger-expert-share 0.3 --workers 2 --no-progress
date -u +"combine %T"
parking-dataset combine --repo-id lerobot_parkformer/parking_s26_default_data_bev --overwrite --sources \
    lerobot_parkformer/parking_sag_expert_lot_bev lerobot_parkformer/parking_sag_expert_par_om05_bev \
    lerobot_parkformer/parking_sag_expert_lane_om05_bev lerobot_parkformer/parking_sag_dagger_ahead2g_bev
date -u +"done %T"
