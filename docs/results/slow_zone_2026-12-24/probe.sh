#!/usr/bin/env bash
# Session 52: the speed limit near obstacles (obstacle_slow_speed) probed on the street failures of edc (session
# 51) and smdgohl (session 48): probe.sh NAME BASE SPEED [LOOKAHEAD [MARGIN]] -> /tmp/pf_NAME, then the probe line.
source docs/results/hold_box_2026-12-24/common.sh
name=$1; base=$2; speed=$3; look=${4:-2.0}; margin=${5:-0.3}
copy_with $name $base "{\"obstacle_slow_speed\": $speed, \"obstacle_slow_lookahead_m\": $look, \"obstacle_slow_margin_m\": $margin}"
python docs/results/deep_ensemble_2026-12-24/probe_runs.py /tmp/pf_$name /tmp/bench_${base}_parallel/table.json
