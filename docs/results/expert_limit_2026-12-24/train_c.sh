#!/usr/bin/env bash
# Session 53 (prereg addendum 74): train.sh again at seed 1012 (ma-c's seed): mac2 (control) and masc (limited labels).
# Same data as train.sh (its combines must have run), side by side.
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
SEED=1012
train() {
  n=$1; data=$2; t=$(date +%s)
  rm -rf /tmp/pf_$n
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
    --dataset.repo_id=lerobot_parkformer/$data --steps=1000 --save_freq=1000 --output_dir=/tmp/pf_$n --seed=$SEED \
    > /tmp/s53/train_$n.log 2>&1
  echo "train $n rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
train mac2 parking_s26_default_data_bev & train masc parking_s53_slow_data_bev & wait
