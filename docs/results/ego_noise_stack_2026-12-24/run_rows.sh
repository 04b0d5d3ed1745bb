#!/usr/bin/env bash
# Session 54 (prereg addendum 78): mn-d and mn-c (train.sh) under the shipped stack (smd2gohml's config fields),
# street then lot, full protocol, two at a time.
source docs/results/hold_box_2026-12-24/common.sh
for s in d c; do
  [ -d /tmp/pf_mn$s ] || cp -r /tmp/pf_mn-$s/checkpoints/last/pretrained_model /tmp/pf_mn$s
  copy_with smn${s}gohml mn$s "$STACK_FIELDS"
done
bench smndgohml parallel & bench smncgohml parallel & wait
bench smndgohml perpendicular & bench smncgohml perpendicular & wait
