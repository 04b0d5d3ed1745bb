#!/usr/bin/env bash
# Session 51 (prereg addendum 65): row edcr = edc + obstacle_brake_reaction_s 0.2, street only (needs /tmp/pf_edc
# from run_edc.sh).
source docs/results/hold_box_2026-12-24/common.sh
copy_with edcr edc '{"obstacle_brake_reaction_s": 0.2}'
bench edcr parallel
