#!/usr/bin/env bash
# Session 34: arm yo (prereg addendum 15, staged by addendum 17). Usage: run_yo.sh "a 1010" "b 1011"
# Trains the given seeds two at a time, then runs both scenarios' full protocol for each (lot first).
exec "$(dirname "$0")/../../../bench/run_arm.sh" yo lerobot_parkformer/parking_s26_default_data_bev \
    "--policy.brake_onset_loss_weight=3.0 --policy.brake_onset_near_pedestrian=true" "$@"
