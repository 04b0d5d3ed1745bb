#!/usr/bin/env bash
# Session 52 (prereg addendum 69): smcgohmlsg (smcgohml + the limit off within 1.5 m of the slot centre) on the lot,
# and edcsg (edcs + the same) on the street, at once. Needs /tmp/pf_smcgohml (session 48) and /tmp/pf_edcs
# (run_rows.sh street).
source docs/results/hold_box_2026-12-24/common.sh
copy_with smcgohmlsg smcgohml \
  '{"obstacle_slow_speed": 1.0, "obstacle_slow_lookahead_m": 2.0, "obstacle_slow_margin_m": 0.3, "obstacle_slow_goal_radius_m": 1.5}'
copy_with edcsg edcs '{"obstacle_slow_goal_radius_m": 1.5}'
bench smcgohmlsg perpendicular & bench edcsg parallel & wait
