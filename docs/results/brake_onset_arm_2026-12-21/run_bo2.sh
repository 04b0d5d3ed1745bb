#!/usr/bin/env bash
# Session 32: arm bo, four seeds, then both scenarios' full protocol for each (run as the parallel tables first;
# the order does not change a figure: every run is seeded).
exec "$(dirname "$0")/../../../bench/run_arm.sh" bo lerobot_parkformer/parking_s26_default_data_bev \
    "--policy.brake_onset_loss_weight=3.0" "a 1010" "b 1011" "c 1012" "d 1013"
