#!/usr/bin/env bash
# Session 50 (prereg addendum 61): the late looser park hold (park_hold_late_steps 200, park_hold_late_yaw_deg 1.5)
# on mrds and smdgohl (street) and smdgohml (lot), the three at once.
source docs/results/hold_box_2026-12-24/common.sh
for base in mrds smdgohl smdgohml; do
  copy_with ${base}l $base '{"park_hold_late_steps": 200, "park_hold_late_yaw_deg": 1.5}'
done
bench mrdsl parallel & bench smdgohll parallel & bench smdgohmll perpendicular & wait
