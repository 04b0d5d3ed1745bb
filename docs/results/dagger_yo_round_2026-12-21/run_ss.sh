#!/usr/bin/env bash
# Session 35, arm yds (prereg addendum 20): yd-a and yd-b decoded with decoding="sample_standing" (temperature
# 1.0), no training: copies of their checkpoint folders with config.json edited, then both scenarios' full protocol.
set -euo pipefail
cd /work/main
for n in a b; do
  rm -rf /tmp/pf_yds$n
  cp -r /tmp/pf_yd$n /tmp/pf_yds$n
  c=/tmp/pf_yds$n/checkpoints/last/pretrained_model/config.json
  .venv/bin/python -c "import json,sys; p=sys.argv[1]; d=json.load(open(p)); d.update(decoding='sample_standing', temperature=1.0); json.dump(d, open(p, 'w'), indent=4)" $c
done
TRAIN=0 bash bench/run_arm.sh yds lerobot_parkformer/parking_s35_yo_round_data_bev "" "a 1010" "b 1011"
