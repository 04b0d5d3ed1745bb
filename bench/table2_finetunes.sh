#!/usr/bin/env bash
# Table II at the default's operating point: removal / warm-start fine-tunes (docs/benchmark.md, "Results (session 8)"
# and "Results (session 22)"). Each arm is the default's own base checkpoint fine-tuned exactly like the default,
# with one module changed, then the full protocol.
#
#   HF_LEROBOT_HOME=/tmp/lerobot_home bash bench/table2_finetunes.sh [OUT]      # OUT=outputs/table2_finetunes
#
# With no settings it runs session 8's arms: round 4 (parkformer_bev_dagger4_cpu) fine-tuned 1,000 steps x 64, lr
# 1e-4, plain cross-entropy on holds, seed 1000, on lerobot_parkformer/parking_expert_dagger5_lane_bev (its commands:
# lerobot_parkformer/pretrained/parkformer_bev_dagger5_cpu/TRAINING.md). Environment settings pick another
# operating point (session 22: the default parkformer_bev_opening_cpu's recipe, its TRAINING.md):
#   BASE      checkpoint the arms start from            DATA      dataset repo id
#   EPISODES  --dataset.episodes list (empty: all)      STEPS     fine-tune steps          SEED   training seed
#   COMMON    extra lerobot-train flags for every arm   ARMS      which arms, in pairs (space separated)
# Two arms train side by side with one torch thread each (about 20 min a pair on 2 cores at 1,000 steps), then
# their two benchmarks.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-outputs/table2_finetunes}
export HF_HUB_OFFLINE=1 OMP_NUM_THREADS=1
BASE=${BASE:-lerobot_parkformer/pretrained/parkformer_bev_dagger4_cpu}
DATA=${DATA:-lerobot_parkformer/parking_expert_dagger5_lane_bev}
EPISODES=${EPISODES:-}
STEPS=${STEPS:-1000}
SEED=${SEED:-1000}
COMMON=${COMMON:-}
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
    --policy.path="$BASE" --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 $COMMON ${FLAGS[$arm]} \
    --dataset.repo_id="$DATA" ${EPISODES:+"--dataset.episodes=$EPISODES"} \
    --steps="$STEPS" --save_freq="$STEPS" --output_dir="$dir" --seed="$SEED" > "$OUT/$arm.train.log" 2>&1
}
bench() {
  local arm=$1
  .venv/bin/parking-benchmark --policy "$arm=$OUT/$arm/checkpoints/last/pretrained_model" --train-dir "$arm=$OUT/$arm" \
    --scenarios perpendicular parallel --videos 1 --batch-size 16 --workers 1 --output-dir "$OUT/bench_$arm" \
    > "$OUT/$arm.bench.log" 2>&1
}
read -r -a arms <<< "${ARMS:-parkformer_default_ft no_pedestrian_ft target_concat_ft e2e_style_ft}"
for arm in "${arms[@]}"; do
  [ -n "${FLAGS[$arm]+set}" ] || { echo "unknown arm '$arm' (known: ${!FLAGS[*]})" >&2; exit 2; }
done
[ $(( ${#arms[@]} % 2 )) -eq 0 ] || { echo "ARMS must name an even number of arms (they run in pairs)" >&2; exit 2; }
for ((i = 0; i < ${#arms[@]}; i += 2)); do
  train "${arms[$i]}" & a=$!
  train "${arms[$((i + 1))]}" & b=$!
  wait "$a"; wait "$b"  # a failed training stops the script (set -e)
  bench "${arms[$i]}" & a=$!
  bench "${arms[$((i + 1))]}" & b=$!
  wait "$a"; wait "$b"
done
grep -h "^-> " "$OUT"/*.bench.log
