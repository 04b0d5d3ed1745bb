#!/usr/bin/env bash
# Session 33: the ACT row on the full protocol (record the camera set, train configs/act_cpu.json, benchmark).
set -euo pipefail
cd /work/main
source .venv/bin/activate
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home
date -u +"record start %T"
/usr/bin/time -f "record %e s" parking-dataset record --repo-id lerobot_parkformer/parking_expert_cam \
    --episodes 300 --action-noise 0.1 --bev > /tmp/record_cam.log 2>&1
date -u +"train start %T"
/usr/bin/time -f "train %e s" lerobot-train --config_path=configs/act_cpu.json --output_dir=/tmp/act_cpu --seed=1000 \
    > /tmp/train_act.log 2>&1
date -u +"bench start %T"
for sc in perpendicular parallel; do
  OMP_NUM_THREADS=1 /usr/bin/time -f "bench $sc %e s" parking-benchmark --policy act=/tmp/act_cpu/checkpoints/last/pretrained_model \
      --train-dir act=/tmp/act_cpu --scenarios $sc --videos 1 --batch-size 16 --workers 1 \
      --output-dir /tmp/bench_act_$sc --fresh > /tmp/bench_act_$sc.log 2>&1 &
done
wait
date -u +"done %T"
