#!/usr/bin/env bash
# Session 51 (prereg addendum 63): row edc = smdgohml (session 48) + ensemble_paths [ma-c's smcgohl], full protocol,
# street and lot at once (one core each).
source docs/results/hold_box_2026-12-24/common.sh
copy_with edc smdgohml '{"ensemble_paths": ["/tmp/pf_smcgohl"]}'
bench edc parallel & bench edc perpendicular & wait
