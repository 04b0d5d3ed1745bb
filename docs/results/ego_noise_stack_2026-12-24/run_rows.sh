#!/usr/bin/env bash
# Session 54 (prereg addendum 78): mn-d and mn-c (train.sh) under the shipped stack (smd2gohml's config fields),
# street then lot, full protocol, two at a time.
source docs/results/hold_box_2026-12-24/common.sh
stack='{"decoding": "steer_mean", "pedestrian_guard": "arc_resume", "pedestrian_guard_unstall_steps": 10,
  "pedestrian_guard_lookahead_m": 2.0, "obstacle_brake": true, "park_hold": true, "mirror_ensemble": true}'
for s in d c; do
  [ -d /tmp/pf_mn$s ] || cp -r /tmp/pf_mn-$s/checkpoints/last/pretrained_model /tmp/pf_mn$s
  copy_with smn${s}gohml mn$s "$stack"
done
bench smndgohml parallel & bench smncgohml parallel & wait
bench smndgohml perpendicular & bench smncgohml perpendicular & wait
