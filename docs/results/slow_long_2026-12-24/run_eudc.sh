#!/usr/bin/env bash
# Session 56 (prereg addendum 83, descriptive): eudc = smudgohml + ensemble_paths [smucgohml], street, full protocol.
# Needs /tmp/pf_smudgohml and /tmp/pf_smucgohml (train_cont.sh).
source docs/results/hold_box_2026-12-24/common.sh
copy_with eudc smudgohml '{"ensemble_paths": ["/tmp/pf_smucgohml"]}'
bench eudc parallel
