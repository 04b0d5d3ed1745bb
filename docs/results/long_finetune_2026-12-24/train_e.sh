#!/usr/bin/env bash
# Session 55 (prereg addendum 80): train.sh's 3,000-step recipe at seed 1014 (mt-e), alone, two torch threads; then
# the stack's street row (smtegohml), full protocol.
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=2
source .venv/bin/activate
mkdir -p /tmp/s55
t=$(date +%s); rm -rf /tmp/pf_mt-e
lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
  --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 \
  --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
  --dataset.repo_id=lerobot_parkformer/parking_s26_default_data_bev --steps=3000 --save_freq=3000 \
  --output_dir=/tmp/pf_mt-e --seed=1014 > /tmp/s55/train_mt-e.log 2>&1
echo "train mt-e rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
source docs/results/hold_box_2026-12-24/common.sh
rm -rf /tmp/pf_mte && cp -r /tmp/pf_mt-e/checkpoints/last/pretrained_model /tmp/pf_mte
copy_with smtegohml mte "$STACK_FIELDS"
bench smtegohml parallel
