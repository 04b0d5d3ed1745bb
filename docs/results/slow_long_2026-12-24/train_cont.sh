#!/usr/bin/env bash
# Session 56 (prereg addendum 82): a second 3,000-step stage on session 55's 3,000-step networks (mt-d, mt-c): the same
# recipe from their weights at peak lr 5e-5 (warm-up 200, cosine to zero) and fresh data-order seeds 2013 / 2012
# (mu-d, mu-c: 6,000 steps in all), side by side; then each under the shipped stack's fields (smudgohml, smucgohml).
# Needs /tmp/pf_mt-d, /tmp/pf_mt-c (docs/results/long_finetune_2026-12-24/train.sh) and parking_s26_default_data_bev.
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
mkdir -p /tmp/s56
train() {
  n=$1; from=$2; seed=$3; t=$(date +%s)
  rm -rf /tmp/pf_$n
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=/tmp/pf_$from/checkpoints/last/pretrained_model --policy.optimizer_lr=5e-5 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
    --dataset.repo_id=lerobot_parkformer/parking_s26_default_data_bev --steps=3000 --save_freq=3000 \
    --output_dir=/tmp/pf_$n --seed=$seed > /tmp/s56/train_$n.log 2>&1
  echo "train $n rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
train mu-d mt-d 2013 & train mu-c mt-c 2012 & wait
source docs/results/hold_box_2026-12-24/common.sh
for s in d c; do
  rm -rf /tmp/pf_mu$s && cp -r /tmp/pf_mu-$s/checkpoints/last/pretrained_model /tmp/pf_mu$s
  copy_with smu${s}gohml mu$s "$STACK_FIELDS"
done
bench smudgohml parallel & bench smucgohml parallel & wait
bench smudgohml perpendicular & bench smucgohml perpendicular & wait
