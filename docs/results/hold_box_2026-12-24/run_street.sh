#!/usr/bin/env bash
# Session 50 (prereg addendum 60): the street rows with the looser park hold (park_hold_yaw_deg 1.5), two at a
# time: copies of mrds, mrcs (session 49's addendum 59), smdgohl, smcgohl (session 48) with that one field changed.
source docs/results/hold_box_2026-12-24/common.sh
for base in mrds mrcs smdgohl smcgohl; do copy_with ${base}h $base '{"park_hold_yaw_deg": 1.5}'; done
bench mrdsh parallel & bench mrcsh parallel & wait
bench smdgohlh parallel & bench smcgohlh parallel & wait
