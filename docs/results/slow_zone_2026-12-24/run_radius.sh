#!/usr/bin/env bash
# Session 52 (prereg addendum 68): the speed limit off within 1.5 m of the slot centre, street, two seeds at once.
# Needs /tmp/pf_smdgohls and /tmp/pf_smcgohls from run_rows.sh street.
source docs/results/hold_box_2026-12-24/common.sh
copy_with smdgohlsg smdgohls '{"obstacle_slow_goal_radius_m": 1.5}'
copy_with smcgohlsg smcgohls '{"obstacle_slow_goal_radius_m": 1.5}'
bench smdgohlsg parallel & bench smcgohlsg parallel & wait
