#!/usr/bin/env bash
# Session 58 (prereg addendum 87): 240 expert street episodes from close starts with the slot ahead and open lanes
# (seed 63000, starts 2.5-7 m, the default street sets' options), added to addendum 84's data; addendum 85's stage on
# it (mt-d / mt-c, 1,000 steps, lr 5e-5, seeds 3013 / 3012: mw-d, mw-c), side by side; then each under the shipped
# stack's fields (smwdgohml, smwcgohml), street, then lot. Needs the default's four sets, session 57's set
# (docs/results/lane_close_2026-12-24/run.sh) and /tmp/pf_mt-d, /tmp/pf_mt-c. `record` and `train` run apart.
source docs/results/hold_box_2026-12-24/common.sh
mkdir -p /tmp/s58
if [ "${1:-all}" != train ]; then
  date -u +"record %T"
  parking-dataset record --repo-id lerobot_parkformer/parking_s58_expert_close_ahead_om05_bev --episodes 240 \
      --scenarios parallel --bev --no-cameras --action-noise 0.1 --seed 63000 --start-distance 2.5,7 \
      --start-side ahead --expert-opening-margin 0.5 --workers ${WORKERS:-2} --no-progress --overwrite
  date -u +"combine %T"
  parking-dataset combine --repo-id lerobot_parkformer/parking_s58_close_data_bev --overwrite --sources \
      lerobot_parkformer/parking_sag_expert_lot_bev lerobot_parkformer/parking_sag_expert_par_om05_bev \
      lerobot_parkformer/parking_sag_expert_lane_om05_bev lerobot_parkformer/parking_sag_dagger_ahead2g_bev \
      lerobot_parkformer/parking_s57_expert_lane_close_om05_bev lerobot_parkformer/parking_s58_expert_close_ahead_om05_bev
fi
if [ "${1:-all}" != record ]; then
  date -u +"train %T"
  D=parking_s58_close_data_bev; W=checkpoints/last/pretrained_model
  finetune mw-d /tmp/pf_mt-d/$W 5e-5 $D 1000 3013 & finetune mw-c /tmp/pf_mt-c/$W 5e-5 $D 1000 3012 & wait
  stack_rows mw
fi
date -u +"done %T"
