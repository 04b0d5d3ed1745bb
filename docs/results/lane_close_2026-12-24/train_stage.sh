#!/usr/bin/env bash
# Session 57 (prereg addendum 85): a 1,000-step stage on session 55's 3,000-step networks (mt-d, mt-c) from their
# weights on addendum 84's data (the default's four sets plus the expert's close lane-end starts), peak lr 5e-5
# (warm-up 200, cosine to zero), data-order seeds 3013 / 3012 (mv-d, mv-c), side by side; then each under the
# shipped stack's fields (smvdgohml, smvcgohml), street, then lot. Needs /tmp/pf_mt-d, /tmp/pf_mt-c
# (docs/results/long_finetune_2026-12-24/train.sh) and parking_s57_lane_close_data_bev (run.sh).
source docs/results/hold_box_2026-12-24/common.sh
mkdir -p /tmp/s57
train() {
  n=$1; from=$2; seed=$3; t=$(date +%s)
  rm -rf /tmp/pf_$n
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=/tmp/pf_$from/checkpoints/last/pretrained_model --policy.optimizer_lr=5e-5 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
    --dataset.repo_id=lerobot_parkformer/parking_s57_lane_close_data_bev --steps=1000 --save_freq=1000 \
    --output_dir=/tmp/pf_$n --seed=$seed > /tmp/s57/train_$n.log 2>&1
  echo "train $n rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
train mv-d mt-d 3013 & train mv-c mt-c 3012 & wait
for s in d c; do
  rm -rf /tmp/pf_mv$s && cp -r /tmp/pf_mv-$s/checkpoints/last/pretrained_model /tmp/pf_mv$s
  copy_with smv${s}gohml mv$s "$STACK_FIELDS"
done
bench smvdgohml parallel & bench smvcgohml parallel & wait
bench smvdgohml perpendicular & bench smvcgohml perpendicular & wait
date -u +"done %T"
