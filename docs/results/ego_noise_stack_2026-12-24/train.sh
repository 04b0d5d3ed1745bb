#!/usr/bin/env bash
# Session 54 (prereg addendum 78): mad2's / mac2's recipe (docs/results/expert_limit_2026-12-24/train.sh, train_c.sh)
# plus session 14's training-only noise on the ego state's acceleration and steer, at seeds 1013 (mn-d) and 1012
# (mn-c), side by side. Needs the combined default data of train.sh (parking_s26_default_data_bev).
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
train() {
  n=$1; seed=$2; t=$(date +%s)
  rm -rf /tmp/pf_$n
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
    '--policy.ego_state_noise_std=[0.0,0.5,0.5,0.0]' \
    --dataset.repo_id=lerobot_parkformer/parking_s26_default_data_bev --steps=1000 --save_freq=1000 \
    --output_dir=/tmp/pf_$n --seed=$seed > /tmp/s54/train_$n.log 2>&1
  echo "train $n rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
train mn-d 1013 & train mn-c 1012 & wait
