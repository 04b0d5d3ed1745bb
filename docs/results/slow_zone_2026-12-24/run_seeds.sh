#!/usr/bin/env bash
# Session 52 (prereg addendum 70): the speed limit with the 1.5 m radius on the stack's other two seeds (ma-a,
# ma-b), street, both at once. Needs session 48's /tmp/pf_smagohl and /tmp/pf_smbgohl.
source docs/results/hold_box_2026-12-24/common.sh
slow='{"obstacle_slow_speed": 1.0, "obstacle_slow_lookahead_m": 2.0, "obstacle_slow_margin_m": 0.3, "obstacle_slow_goal_radius_m": 1.5}'
copy_with smagohlsg smagohl "$slow"; copy_with smbgohlsg smbgohl "$slow"
bench smagohlsg parallel & bench smbgohlsg parallel & wait
