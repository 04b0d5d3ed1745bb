#!/usr/bin/env bash
# Session 53 (prereg addendum 72): ma-d's recipe (docs/results/steer_mean_2026-12-23/train_cd.sh, seed 1013) twice,
# side by side: mad2 on the re-recorded default data (the control), mas on the same data with the two street expert
# sets recorded under the expert's speed limit (record_slow.sh).
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
parking-dataset combine --repo-id lerobot_parkformer/parking_s26_default_data_bev --overwrite --sources \
    lerobot_parkformer/parking_sag_expert_lot_bev lerobot_parkformer/parking_sag_expert_par_om05_bev \
    lerobot_parkformer/parking_sag_expert_lane_om05_bev lerobot_parkformer/parking_sag_dagger_ahead2g_bev
parking-dataset combine --repo-id lerobot_parkformer/parking_s53_slow_data_bev --overwrite --sources \
    lerobot_parkformer/parking_sag_expert_lot_bev lerobot_parkformer/parking_s53_slow_par_om05_bev \
    lerobot_parkformer/parking_s53_slow_lane_om05_bev lerobot_parkformer/parking_sag_dagger_ahead2g_bev
train() {
  n=$1; data=$2; t=$(date +%s)
  rm -rf /tmp/pf_$n
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
    --dataset.repo_id=lerobot_parkformer/$data --steps=1000 --save_freq=1000 --output_dir=/tmp/pf_$n --seed=1013 \
    > /tmp/s53/train_$n.log 2>&1
  echo "train $n rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
train mad2 parking_s26_default_data_bev & train mas parking_s53_slow_data_bev & wait
