#!/usr/bin/env bash
# Session 52 (prereg addendum 67): the speed limit near obstacles on the stack. run_rows.sh street | lot
# street: smdgohls, smcgohls and edcs on the street (three jobs at once); lot: edcs and smdgohmls on the lot.
# Needs session 48's /tmp/pf_smdgohl, pf_smcgohl, pf_smdgohml and session 51's /tmp/pf_edc.
source docs/results/hold_box_2026-12-24/common.sh
slow='{"obstacle_slow_speed": 1.0, "obstacle_slow_lookahead_m": 2.0, "obstacle_slow_margin_m": 0.3}'
case $1 in
  street)
    copy_with smdgohls smdgohl "$slow"; copy_with smcgohls smcgohl "$slow"; copy_with edcs edc "$slow"
    bench smdgohls parallel & bench smcgohls parallel & bench edcs parallel & wait ;;
  lot)
    copy_with edcs edc "$slow"; copy_with smdgohmls smdgohml "$slow"
    bench edcs perpendicular & bench smdgohmls perpendicular & wait ;;
  *) echo "usage: run_rows.sh street|lot" >&2; exit 2 ;;
esac
