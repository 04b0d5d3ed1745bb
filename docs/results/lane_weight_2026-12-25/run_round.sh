#!/usr/bin/env bash
# Session 59 (prereg addendum 90): a lane-end DAgger round (240 street episodes, seed 64000, driven by mv-d under the
# shipped stack, expert share 0.3, labelled by the expert that re-plans on the move), appended to addendum 85's data;
# addendum 85's stage on it with the round's frames training the steer only (--policy.steer_only_from_episode=2040:
# the default's four sets and session 57's set are episodes 0-2,039), mt-d / mt-c -> mz-d, mz-c side by side; each
# under the shipped stack's fields (smzdgohml, smzcgohml), street, then lot. Needs the default's four sets, session
# 57's set, /tmp/pf_smvdgohml (docs/results/lane_close_2026-12-24/run.sh) and /tmp/pf_mt-d, /tmp/pf_mt-c. `round`,
# `train` and `lot` run apart (default: all).
source docs/results/hold_box_2026-12-24/common.sh
mkdir -p /tmp/s59
R=lerobot_parkformer/parking_s59_dagger_lane_end_rm_bev
if [ "${1:-all}" = all ] || [ "$1" = round ]; then
  date -u +"round %T"
  parking-dataset record --repo-id $R --episodes 240 --scenarios parallel --bev --no-cameras --seed 64000 \
      --start-distance 2.5,6 --start-side any --lane-end-prob 1.0 --lane-end-side ahead --expert-opening-margin 0.5 \
      --dagger /tmp/pf_smvdgohml --dagger-expert-share 0.3 --dagger-replan-moving --workers 2 --no-progress --overwrite
  date -u +"combine %T"
  parking-dataset combine --repo-id lerobot_parkformer/parking_s59_round_steer_data_bev --overwrite --sources \
      lerobot_parkformer/parking_sag_expert_lot_bev lerobot_parkformer/parking_sag_expert_par_om05_bev \
      lerobot_parkformer/parking_sag_expert_lane_om05_bev lerobot_parkformer/parking_sag_dagger_ahead2g_bev \
      lerobot_parkformer/parking_s57_expert_lane_close_om05_bev $R
fi
if [ "${1:-all}" = all ] || [ "$1" = train ]; then
  date -u +"train %T"
  D=parking_s59_round_steer_data_bev; W=checkpoints/last/pretrained_model; X=--policy.steer_only_from_episode=2040
  finetune mz-d /tmp/pf_mt-d/$W 5e-5 $D 1000 3013 $X & finetune mz-c /tmp/pf_mt-c/$W 5e-5 $D 1000 3012 $X & wait
  for s in d c; do
    rm -rf /tmp/pf_mz$s && cp -r /tmp/pf_mz-$s/$W /tmp/pf_mz$s
    copy_with smz${s}gohml mz$s "$STACK_FIELDS"
  done
  bench smzdgohml parallel & bench smzcgohml parallel & wait
fi
if [ "${1:-all}" = all ] || [ "$1" = lot ]; then
  bench smzdgohml perpendicular & bench smzcgohml perpendicular & wait
fi
date -u +"done %T"
