#!/usr/bin/env bash
# Session 57 (prereg addendum 84): expert demonstrations of slot 5's lane end from close starts. 240 street episodes
# driven by the expert (the default street sets' options: 0.5 m opening, DART noise 0.1) on session 49's round's seeds
# and starts (seed 62000, the planter right ahead of the target, starts 2.5-6 m from the slot on either side), added
# to the default's four sets; then mad2's / mac2's recipe (1,000 steps from the opening default, seeds 1013 / 1012) on
# that data, side by side (mx-d, mx-c); then each under the shipped stack's fields (smxdgohml, smxcgohml), street
# first, then lot. Needs the default's four sets (docs/results/expert_limit_2026-12-24/record_default.sh).
source docs/results/hold_box_2026-12-24/common.sh
mkdir -p /tmp/s57
date -u +"record %T"
parking-dataset record --repo-id lerobot_parkformer/parking_s57_expert_lane_close_om05_bev --episodes 240 \
    --scenarios parallel --bev --no-cameras --action-noise 0.1 --seed 62000 --start-distance 2.5,6 \
    --start-side any --lane-end-prob 1.0 --lane-end-side ahead --expert-opening-margin 0.5 --workers 2 \
    --no-progress --overwrite
date -u +"combine %T"
parking-dataset combine --repo-id lerobot_parkformer/parking_s57_lane_close_data_bev --overwrite --sources \
    lerobot_parkformer/parking_sag_expert_lot_bev lerobot_parkformer/parking_sag_expert_par_om05_bev \
    lerobot_parkformer/parking_sag_expert_lane_om05_bev lerobot_parkformer/parking_sag_dagger_ahead2g_bev \
    lerobot_parkformer/parking_s57_expert_lane_close_om05_bev
date -u +"train %T"
train() {
  n=$1; seed=$2; t=$(date +%s)
  rm -rf /tmp/pf_$n
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
    --dataset.repo_id=lerobot_parkformer/parking_s57_lane_close_data_bev --steps=1000 --save_freq=1000 \
    --output_dir=/tmp/pf_$n --seed=$seed > /tmp/s57/train_$n.log 2>&1
  echo "train $n rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
train mx-d 1013 & train mx-c 1012 & wait
for s in d c; do
  rm -rf /tmp/pf_mx$s && cp -r /tmp/pf_mx-$s/checkpoints/last/pretrained_model /tmp/pf_mx$s
  copy_with smx${s}gohml mx$s "$STACK_FIELDS"
done
bench smxdgohml parallel & bench smxcgohml parallel & wait
bench smxdgohml perpendicular & bench smxcgohml perpendicular & wait
date -u +"done %T"
