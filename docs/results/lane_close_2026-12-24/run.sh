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
D=parking_s57_lane_close_data_bev; O=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu
finetune mx-d $O 1e-4 $D 1000 1013 & finetune mx-c $O 1e-4 $D 1000 1012 & wait
stack_rows mx
date -u +"done %T"
