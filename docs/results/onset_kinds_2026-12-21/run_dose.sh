#!/usr/bin/env bash
set -euo pipefail
cd /work/main
source .venv/bin/activate
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
common="--config_path=configs/parkformer_bev_dagger_cpu.json --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --dataset.repo_id=lerobot_parkformer/parking_s26_default_data_bev --steps=200 --save_freq=200 --log_freq=50 --policy.scheduler_warmup_steps=50 --seed=1010"
date -u +"train %T"
/usr/bin/time -f "dw1 %e s" lerobot-train $common --output_dir=/tmp/pf_dose33_w1 > /tmp/train_dose33_w1.log 2>&1 &
/usr/bin/time -f "dy3 %e s" lerobot-train $common --policy.brake_onset_loss_weight=3.0 --policy.brake_onset_near_pedestrian=true --output_dir=/tmp/pf_dose33_y3 > /tmp/train_dose33_y3.log 2>&1 &
wait
date -u +"probe %T"
for arm in w1 y3; do
  for set in parking_sag_expert_lot_bev parking_sag_expert_par_om05_bev; do
    python bench/yield_probe.py frames /tmp/pf_dose33_$arm/checkpoints/last/pretrained_model \
      --repo-id lerobot_parkformer/$set --threads 1 --output /tmp/yield_frames33_${arm}_$set.json > /tmp/probe33_${arm}_$set.log 2>&1 &
  done
  wait
done
date -u +"done %T"
