cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
r() { t=$(date +%s); parking-dataset record "$@" > /tmp/s53/rec_${2##*/}.log 2>&1; echo "${2##*/} rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"; }
r --repo-id lerobot_parkformer/parking_sag_expert_lot_bev --episodes 450 \
    --scenarios perpendicular --bev --no-cameras --action-noise 0.1 --seed 16000 --workers 2
r --repo-id lerobot_parkformer/parking_sag_expert_par_om05_bev --episodes 450 \
    --scenarios parallel --bev --no-cameras --action-noise 0.1 --seed 16450 --workers 2 --expert-opening-margin 0.5
r --repo-id lerobot_parkformer/parking_sag_expert_lane_om05_bev --episodes 450 --bev \
    --no-cameras --action-noise 0.1 --scenarios parallel --lane-end-prob 0.5 --seed 17000 --workers 2 \
    --expert-opening-margin 0.5
r --repo-id lerobot_parkformer/parking_sag_dagger_ahead2g_bev --episodes 450 \
    --scenarios perpendicular --bev --no-cameras --seed 36000 --start-distance 6.5,8.5 --start-side ahead \
    --dagger lerobot_parkformer/pretrained/parkformer_bev_ahead_cpu --dagger-expert-share 0.3 --workers 2
