#!/usr/bin/env bash
# One DAgger round for the GT-BEV ParkFormer (docs/benchmark.md, "Results (session 3)" to "(session 5)"):
#
#   bash bench/dagger_round.sh ROUND CHECKPOINT [EXPERT_SHARE] [STEPS] [OUT] [LR] [EPISODES] [HOLD_WEIGHT]
#
# 1. the policy CHECKPOINT drives EPISODES (default 600) train-split episodes (seeds 4000 + 1000 * ROUND onwards), a share
#    EXPERT_SHARE of the steps executed by the expert, every frame labelled by the expert
#    (parking-dataset record --dagger) -> lerobot_parkformer/parking_dagger<ROUND>_bev;
# 2. the expert dataset lerobot_parkformer/parking_expert_bev (record it first, see docs/dataset.md) and the DAgger
#    datasets of rounds 1..ROUND (or of the rounds listed in $DAGGER_ROUNDS, e.g. DAGGER_ROUNDS="4") are combined
#    into lerobot_parkformer/parking_expert_dagger<ROUND>_bev;
# 3. CHECKPOINT is fine-tuned on the combination for STEPS steps x 64 (configs/parkformer_bev_dagger_cpu.json) at
#    the peak learning rate LR (default: the checkpoint's own, 5e-4 for the shipped ones; warm-up 200 steps, then
#    cosine decay to zero at STEPS) and the hold-sample loss weight HOLD_WEIGHT (default: the checkpoint's, 0.2
#    for rounds 0-3; round 4 used 1.0, see lerobot_parkformer/pretrained/parkformer_bev_dagger4_cpu/TRAINING.md);
# 4. the result is evaluated on the benchmark's quick protocol.
# The shipped rounds: 1 = parkformer_bev_cpu, share 0.5, 1000 steps (-> parkformer_bev_dagger1_cpu);
# 2 = parkformer_bev_dagger1_cpu, 0.5, 700; 3 = the round-2 result, 0.3, 1500 (-> parkformer_bev_dagger3_cpu);
# 4 = parkformer_bev_dagger3_cpu, 0.3, 1000, lr 1e-4, 900 episodes, hold weight 1.0, DAGGER_ROUNDS="4"
#     (-> parkformer_bev_dagger4_cpu).
# 5 = parkformer_bev_dagger4_cpu, 0.3, 1000, lr 1e-4, 900 episodes, hold weight 1.0, DAGGER_ROUNDS="5",
#     LANE_EPISODES="600 450" (-> parkformer_bev_dagger5_cpu).
# LANE_EPISODES="E D" adds two street-only recordings with the lane-end randomisation (--lane-end-prob
# ${LANE_END_PROB:-0.5}, docs/dataset.md) to the combination: E expert episodes (DART noise 0.1, seed 20000;
# lerobot_parkformer/parking_expert_lane_bev, recorded only if it is not in the cache yet) and D episodes that
# CHECKPOINT drives (seed 16000 + 1000 * ROUND; lerobot_parkformer/parking_dagger<ROUND>_lane_bev).
# Datasets go to $HF_LEROBOT_HOME (LeRobot's cache), training output and the table to OUT (default
# outputs/dagger<ROUND>).
set -euo pipefail
cd "$(dirname "$0")/.."
USAGE="usage: bench/dagger_round.sh ROUND CHECKPOINT [EXPERT_SHARE] [STEPS] [OUT] [LR] [EPISODES] [HOLD_WEIGHT]"
ROUND=${1:?$USAGE}
CKPT=${2:?$USAGE}
SHARE=${3:-0.5}
STEPS=${4:-1000}
OUT=${5:-outputs/dagger$ROUND}
LR=${6:-}
EPISODES=${7:-600}
HOLD=${8:-}
export HF_HUB_OFFLINE=1
SOURCES=(lerobot_parkformer/parking_expert_bev)
ROUNDS=${DAGGER_ROUNDS:-$(seq -s ' ' 1 "$ROUND")}
for r in $ROUNDS; do SOURCES+=("lerobot_parkformer/parking_dagger${r}_bev"); done
TRAIN_ARGS=()
if [[ -n "$LR" ]]; then TRAIN_ARGS+=(--policy.optimizer_lr="$LR"); fi
if [[ -n "$HOLD" ]]; then TRAIN_ARGS+=(--policy.hold_loss_weight="$HOLD"); fi
mkdir -p "$OUT"
.venv/bin/parking-dataset record --repo-id "lerobot_parkformer/parking_dagger${ROUND}_bev" --episodes "$EPISODES" --bev \
  --no-cameras --seed $((4000 + 1000 * ROUND)) --dagger "$CKPT" --dagger-expert-share "$SHARE" --no-progress
if [[ -n "${LANE_EPISODES:-}" ]]; then
  read -r LANE_EXPERT LANE_DAGGER <<< "$LANE_EPISODES"
  LANE_P=${LANE_END_PROB:-0.5}
  CACHE=${HF_LEROBOT_HOME:-$HOME/.cache/huggingface/lerobot}
  if [[ ! -f "$CACHE/lerobot_parkformer/parking_expert_lane_bev/meta/info.json" ]]; then
    .venv/bin/parking-dataset record --repo-id lerobot_parkformer/parking_expert_lane_bev --episodes "$LANE_EXPERT" \
      --scenarios parallel --bev --no-cameras --action-noise 0.1 --seed 20000 --lane-end-prob "$LANE_P" --no-progress
  fi
  .venv/bin/parking-dataset record --repo-id "lerobot_parkformer/parking_dagger${ROUND}_lane_bev" \
    --episodes "$LANE_DAGGER" --scenarios parallel --bev --no-cameras --seed $((16000 + 1000 * ROUND)) \
    --dagger "$CKPT" --dagger-expert-share "$SHARE" --lane-end-prob "$LANE_P" --no-progress
  SOURCES+=(lerobot_parkformer/parking_expert_lane_bev "lerobot_parkformer/parking_dagger${ROUND}_lane_bev")
  COMBINED="lerobot_parkformer/parking_expert_dagger${ROUND}_lane_bev"
else
  COMBINED="lerobot_parkformer/parking_expert_dagger${ROUND}_bev"
fi
.venv/bin/parking-dataset combine --repo-id "$COMBINED" --overwrite --sources "${SOURCES[@]}"
rm -rf "$OUT/train"
.venv/bin/lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json --policy.path="$CKPT" "${TRAIN_ARGS[@]}" \
  --dataset.repo_id="$COMBINED" --steps="$STEPS" --save_freq="$STEPS" \
  --output_dir="$OUT/train" --seed=1000 > "$OUT/train.log" 2>&1
.venv/bin/parking-benchmark --policy "parkformer_bev_dagger${ROUND}=$OUT/train/checkpoints/last/pretrained_model" \
  --train-dir "parkformer_bev_dagger${ROUND}=$OUT/train" --quick --videos 1 --batch-size 16 --output-dir "$OUT/benchmark"
