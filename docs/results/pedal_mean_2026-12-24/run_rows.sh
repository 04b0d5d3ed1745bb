#!/usr/bin/env bash
# Session 54 (prereg addendum 76, exploratory): pedal_mean_moving on session 53's two controls under the stack.
#   run_rows.sh street : smc2gohlpm and smd2gohlpm (street, full protocol), side by side
#   run_rows.sh throttle : smc2gohlpt and smd2gohlpt (+ pedal_mean_throttle_only; addendum 77), street, side by side
#   run_rows.sh lot    : smc2gohmlpm and smd2gohmlpm (lot), side by side; only after a pooled street gain
# Needs session 53's rows (/tmp/pf_smc2gohl, /tmp/pf_smd2gohl; docs/results/expert_limit_2026-12-24/run_rows.sh)
# and session 54's smc2gohml (docs/results/shipped_stack_2026-12-24/run_rows.sh).
source docs/results/hold_box_2026-12-24/common.sh
case $1 in
  street)
    copy_with smc2gohlpm smc2gohl '{"pedal_mean_moving": true}'
    copy_with smd2gohlpm smd2gohl '{"pedal_mean_moving": true}'
    bench smc2gohlpm parallel & bench smd2gohlpm parallel & wait ;;
  throttle)
    copy_with smc2gohlpt smc2gohlpm '{"pedal_mean_throttle_only": true}'
    copy_with smd2gohlpt smd2gohlpm '{"pedal_mean_throttle_only": true}'
    bench smc2gohlpt parallel & bench smd2gohlpt parallel & wait ;;
  lot)
    copy_with smc2gohmlpm smc2gohml '{"pedal_mean_moving": true}'
    copy_with smd2gohmlpm smd2gohml '{"pedal_mean_moving": true}'
    bench smc2gohmlpm perpendicular & bench smd2gohmlpm perpendicular & wait ;;
  *) echo "usage: run_rows.sh street|throttle|lot" >&2; exit 2 ;;
esac
