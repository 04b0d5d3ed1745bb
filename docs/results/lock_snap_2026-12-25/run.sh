#!/usr/bin/env bash
# Session 58 (prereg addendum 86): `steer_mean_lock_snap` 0.8 on the shipped stack (smd2gohml), its second seed
# (smc2gohml) and session 57's stage (smvdgohml, smvcgohml): rows smd2gohmlk, smc2gohmlk, smvdgohmlk, smvcgohmlk,
# street two side by side, then the lot two side by side, full protocol. Needs the four folders /tmp/pf_<row>
# (docs/results/shipped_stack_2026-12-24, docs/results/lane_close_2026-12-24/train_stage.sh).
source docs/results/hold_box_2026-12-24/common.sh
for r in smd2gohml smc2gohml smvdgohml smvcgohml; do copy_with ${r}k $r '{"steer_mean_lock_snap": 0.8}'; done
bench smd2gohmlk parallel & bench smc2gohmlk parallel & wait
bench smvdgohmlk parallel & bench smvcgohmlk parallel & wait
bench smd2gohmlk perpendicular & bench smc2gohmlk perpendicular & wait
bench smvdgohmlk perpendicular & bench smvcgohmlk perpendicular & wait
date -u +"done %T"
