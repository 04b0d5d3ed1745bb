#!/usr/bin/env bash
# Session 55 (prereg addendum 79): mt-d and mt-c (train.sh) under the shipped stack (smd2gohml's config fields),
# street then lot, full protocol, two at a time. `run_rows.sh street` or `run_rows.sh lot`.
source docs/results/hold_box_2026-12-24/common.sh
for s in d c; do
  [ -d /tmp/pf_mt$s ] || cp -r /tmp/pf_mt-$s/checkpoints/last/pretrained_model /tmp/pf_mt$s
  [ -d /tmp/pf_smt${s}gohml ] || copy_with smt${s}gohml mt$s "$STACK_FIELDS"
done
case "${1:-street}" in
  street) bench smtdgohml parallel & bench smtcgohml parallel & wait ;;
  lot) bench smtdgohml perpendicular & bench smtcgohml perpendicular & wait ;;
esac
