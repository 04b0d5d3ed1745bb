#!/usr/bin/env bash
# Session 59 (prereg addendum 89): session 57's lane-end set (docs/results/lane_close_2026-12-24/run.sh) named three
# times in the combine (its frames drawn 3x as often), the default's four sets once; addendum 85's stage on it (mt-d /
# mt-c, 1,000 steps, lr 5e-5, seeds 3013 / 3012: my-d, my-c), side by side; then each under the shipped stack's fields
# (smydgohml, smycgohml), street, then lot. Needs the default's four sets, session 57's set and /tmp/pf_mt-d,
# /tmp/pf_mt-c. `combine`, `train` and `lot` run apart (default: all).
source docs/results/hold_box_2026-12-24/common.sh
mkdir -p /tmp/s59
L=lerobot_parkformer/parking_s57_expert_lane_close_om05_bev
if [ "${1:-all}" = all ] || [ "$1" = combine ]; then
  date -u +"combine %T"
  parking-dataset combine --repo-id lerobot_parkformer/parking_s59_lane_w3_data_bev --overwrite --sources \
      lerobot_parkformer/parking_sag_expert_lot_bev lerobot_parkformer/parking_sag_expert_par_om05_bev \
      lerobot_parkformer/parking_sag_expert_lane_om05_bev lerobot_parkformer/parking_sag_dagger_ahead2g_bev $L $L $L
fi
if [ "${1:-all}" = all ] || [ "$1" = train ]; then
  date -u +"train %T"
  D=parking_s59_lane_w3_data_bev; W=checkpoints/last/pretrained_model
  finetune my-d /tmp/pf_mt-d/$W 5e-5 $D 1000 3013 & finetune my-c /tmp/pf_mt-c/$W 5e-5 $D 1000 3012 & wait
  for s in d c; do
    rm -rf /tmp/pf_my$s && cp -r /tmp/pf_my-$s/$W /tmp/pf_my$s
    copy_with smy${s}gohml my$s "$STACK_FIELDS"
  done
  bench smydgohml parallel & bench smycgohml parallel & wait
fi
if [ "${1:-all}" = all ] || [ "$1" = lot ]; then
  bench smydgohml perpendicular & bench smycgohml perpendicular & wait
fi
date -u +"done %T"
