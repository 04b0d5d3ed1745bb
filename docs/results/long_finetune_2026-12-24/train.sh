#!/usr/bin/env bash
# Session 55 (prereg addendum 79): mad2's / mac2's recipe (docs/results/expert_limit_2026-12-24/train.sh, train_c.sh)
# at 3,000 steps instead of 1,000, seeds 1013 (mt-d) and 1012 (mt-c), side by side. Needs the combined default data
# of docs/results/expert_limit_2026-12-24 (parking_s26_default_data_bev).
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
mkdir -p /tmp/s55
train() {
  n=$1; seed=$2; t=$(date +%s)
  rm -rf /tmp/pf_$n
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
    --dataset.repo_id=lerobot_parkformer/parking_s26_default_data_bev --steps=3000 --save_freq=3000 \
    --output_dir=/tmp/pf_$n --seed=$seed > /tmp/s55/train_$n.log 2>&1
  echo "train $n rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
train mt-d 1013 & train mt-c 1012 & wait
