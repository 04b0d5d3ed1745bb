#!/usr/bin/env bash
# Session 52 (prereg addendum 71): smdgohmlsg (smdgohml + the limit with the 1.5 m radius), lot. Needs session 48's
# /tmp/pf_smdgohml.
source docs/results/hold_box_2026-12-24/common.sh
copy_with smdgohmlsg smdgohml \
  '{"obstacle_slow_speed": 1.0, "obstacle_slow_lookahead_m": 2.0, "obstacle_slow_margin_m": 0.3, "obstacle_slow_goal_radius_m": 1.5}'
bench smdgohmlsg perpendicular
