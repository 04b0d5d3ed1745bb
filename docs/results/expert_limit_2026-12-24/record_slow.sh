#!/usr/bin/env bash
# Session 53 (prereg addendum 72): the default's two street expert sets re-recorded on their seeds with the expert's
# speed limit near obstacles (--expert-obstacle-slow 1.0), then the treatment's data: the default's four sets with
# these two in place of the originals. Run beside record_default.sh (one worker each here).
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
r() { t=$(date +%s); parking-dataset record "$@" > /tmp/s53/rec_${2##*/}.log 2>&1; echo "${2##*/} rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"; }
r --repo-id lerobot_parkformer/parking_s53_slow_par_om05_bev --episodes 450 \
    --scenarios parallel --bev --no-cameras --action-noise 0.1 --seed 16450 --workers 1 --expert-opening-margin 0.5 \
    --expert-obstacle-slow 1.0
r --repo-id lerobot_parkformer/parking_s53_slow_lane_om05_bev --episodes 450 --bev \
    --no-cameras --action-noise 0.1 --scenarios parallel --lane-end-prob 0.5 --seed 17000 --workers 1 \
    --expert-opening-margin 0.5 --expert-obstacle-slow 1.0
