#!/usr/bin/env bash
# Table II at the default's operating point: the removal / warm-start fine-tunes of session 8 (docs/benchmark.md,
# "Results (session 8)"). Each arm is round 4 (parkformer_bev_dagger4_cpu) fine-tuned exactly like the shipped
# default (1,000 steps x 64, lr 1e-4, plain cross-entropy on holds, seed 1000, on
# lerobot_parkformer/parking_expert_dagger5_lane_bev) with one module changed, then the full protocol.
#
#   HF_LEROBOT_HOME=/tmp/lerobot_home bash bench/table2_finetunes.sh [OUT]      # OUT=outputs/table2_finetunes
#
# Needs the combined dataset (its commands: lerobot_parkformer/pretrained/parkformer_bev_dagger5_cpu/TRAINING.md).
# Two arms train side by side with one torch thread each (about 20 min a pair on 2 cores), then two benchmarks.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-outputs/table2_finetunes}
export HF_HUB_OFFLINE=1 OMP_NUM_THREADS=1
mkdir -p "$OUT"
declare -A FLAGS=(
  [parkformer_default_ft]=""
  [no_pedestrian_ft]="--policy.use_pedestrians=false"
  [target_concat_ft]="--policy.goal_fusion=concat"
  [e2e_style_ft]="--policy.goal_fusion=concat --policy.use_pedestrians=false"
)
train() {
  local arm=$1 dir="$OUT/$1"
  [ -f "$dir/checkpoints/last/pretrained_model/model.safetensors" ] && return 0
  rm -rf "$dir"
  # shellcheck disable=SC2086  # the flags are meant to split
  .venv/bin/lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=lerobot_parkformer/pretrained/parkformer_bev_dagger4_cpu --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 ${FLAGS[$arm]} \
    --dataset.repo_id=lerobot_parkformer/parking_expert_dagger5_lane_bev \
    --steps=1000 --save_freq=1000 --output_dir="$dir" --seed=1000 > "$OUT/$arm.train.log" 2>&1
}
bench() {
  local arm=$1
  .venv/bin/parking-benchmark --policy "$arm=$OUT/$arm/checkpoints/last/pretrained_model" --train-dir "$arm=$OUT/$arm" \
    --scenarios perpendicular parallel --videos 1 --batch-size 16 --workers 1 --output-dir "$OUT/bench_$arm" \
    > "$OUT/$arm.bench.log" 2>&1
}
arms=(parkformer_default_ft no_pedestrian_ft target_concat_ft e2e_style_ft)
for i in 0 2; do
  train "${arms[$i]}" & a=$!
  train "${arms[$((i + 1))]}" & b=$!
  wait "$a"; wait "$b"  # a failed training stops the script (set -e)
  bench "${arms[$i]}" & a=$!
  bench "${arms[$((i + 1))]}" & b=$!
  wait "$a"; wait "$b"
done
grep -h "^-> " "$OUT"/*.bench.log
