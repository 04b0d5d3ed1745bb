#!/usr/bin/env bash
# Session 34: arm bh (prereg addendum 18). Usage: run_bh.sh "a 1010" "b 1011"
# Trains the given seeds two at a time, then runs both scenarios' full protocol for each (lot first).
HOLD=0.5 exec "$(dirname "$0")/../../../bench/run_arm.sh" bh lerobot_parkformer/parking_s26_default_data_bev \
    "--policy.brake_onset_loss_weight=3.0" "$@"
