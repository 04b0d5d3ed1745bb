#!/usr/bin/env bash
# Session 50 (prereg addendum 62): mrdsl with the obstacle brake's 0.2 s reaction (mrdslr), street. Needs run_late.sh's
# /tmp/pf_mrdsl.
source docs/results/hold_box_2026-12-24/common.sh
copy_with mrdslr mrdsl '{"obstacle_brake_reaction_s": 0.2}'
bench mrdslr parallel
