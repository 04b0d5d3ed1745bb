#!/usr/bin/env bash
# Session 37, arm ya (prereg addendum 24): the control's four training sets recorded again with one change, the
# expert's pedestrian guard checks the car's own arc (--expert-yield-path arc) instead of its plan's path, driving
# and labelling. Same commands, seeds and drivers as the default's sets (parkformer_bev_opening_cpu/TRAINING.md,
# docs/benchmark.md "Results (session 19)" and "(session 23)"), then combined as parking_s26_default_data_bev was.
set -euo pipefail
cd "$(dirname "$0")/../../.."
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
Y="--expert-yield-path arc"
t() { local t0; t0=$(date +%s); "$@"; echo "$(( $(date +%s) - t0 )) s: ${*:1:4}"; }
t parking-dataset record --repo-id lerobot_parkformer/parking_s37_arc_expert_lot_bev --episodes 450 \
    --scenarios perpendicular --bev --no-cameras --action-noise 0.1 --seed 16000 --workers 2 $Y --overwrite
t parking-dataset record --repo-id lerobot_parkformer/parking_s37_arc_expert_par_om05_bev --episodes 450 \
    --scenarios parallel --bev --no-cameras --action-noise 0.1 --seed 16450 --workers 2 \
    --expert-opening-margin 0.5 $Y --overwrite
t parking-dataset record --repo-id lerobot_parkformer/parking_s37_arc_expert_lane_om05_bev --episodes 450 --bev \
    --no-cameras --action-noise 0.1 --scenarios parallel --lane-end-prob 0.5 --seed 17000 --workers 2 \
    --expert-opening-margin 0.5 $Y --overwrite
t parking-dataset record --repo-id lerobot_parkformer/parking_s37_arc_dagger_ahead_bev --episodes 450 \
    --scenarios perpendicular --bev --no-cameras --seed 36000 --start-distance 6.5,8.5 --start-side ahead \
    --dagger lerobot_parkformer/pretrained/parkformer_bev_ahead_cpu --dagger-expert-share 0.3 --workers 2 $Y --overwrite
t parking-dataset combine --repo-id lerobot_parkformer/parking_s37_arc_data_bev --overwrite --sources \
    lerobot_parkformer/parking_s37_arc_expert_lot_bev lerobot_parkformer/parking_s37_arc_expert_par_om05_bev \
    lerobot_parkformer/parking_s37_arc_expert_lane_om05_bev lerobot_parkformer/parking_s37_arc_dagger_ahead_bev
echo "DATA DONE $(date)"
