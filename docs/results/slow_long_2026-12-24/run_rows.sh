#!/usr/bin/env bash
# Session 56 (prereg addendum 81): session 52's speed limit with the goal radius (sg) on the three 3,000-step networks
# under the stack (smt?gohml, session 55), street, and mt-e's lot under the stack; four benches at once.
# Needs /tmp/pf_smt{d,c,e}gohml (docs/results/long_finetune_2026-12-24/run_rows.sh and train_e.sh).
source docs/results/hold_box_2026-12-24/common.sh
sg='{"obstacle_slow_speed": 1.0, "obstacle_slow_lookahead_m": 2.0, "obstacle_slow_margin_m": 0.3,
  "obstacle_slow_goal_radius_m": 1.5}'
for s in d c e; do copy_with smt${s}gohmlsg smt${s}gohml "$sg"; done
bench smtdgohmlsg parallel & bench smtcgohmlsg parallel & bench smtegohmlsg parallel &
bench smtegohml perpendicular & wait
