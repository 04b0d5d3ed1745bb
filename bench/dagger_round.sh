#!/usr/bin/env bash
# One DAgger round for the GT-BEV ParkFormer (docs/benchmark.md, "Results (session 3)"):
#
#   bash bench/dagger_round.sh [CHECKPOINT] [OUT]
#
# 1. the policy CHECKPOINT (default: the shipped lerobot_parkformer/pretrained/parkformer_bev_cpu) drives 600
#    train-split episodes (seeds 5000-5599), half of the steps executed by the expert, every frame labelled by the
#    expert (parking-dataset record --dagger);
# 2. those episodes and the expert dataset lerobot_parkformer/parking_expert_bev (record it first, see
#    docs/dataset.md) are combined into lerobot_parkformer/parking_expert_dagger1_bev;
# 3. the checkpoint is fine-tuned on the combination for 1,000 steps x 64 (configs/parkformer_bev_dagger_cpu.json);
# 4. the result is evaluated on the benchmark's quick protocol.
# Datasets go to $HF_LEROBOT_HOME (LeRobot's cache), training output and the table to OUT (default outputs/dagger1).
set -euo pipefail
cd "$(dirname "$0")/.."
CKPT=${1:-lerobot_parkformer/pretrained/parkformer_bev_cpu}
OUT=${2:-outputs/dagger1}
export HF_HUB_OFFLINE=1
mkdir -p "$OUT"
.venv/bin/parking-dataset record --repo-id lerobot_parkformer/parking_dagger1_bev --episodes 600 --bev --no-cameras \
  --seed 5000 --dagger "$CKPT" --dagger-expert-share 0.5 --no-progress
.venv/bin/parking-dataset combine --repo-id lerobot_parkformer/parking_expert_dagger1_bev --overwrite \
  --sources lerobot_parkformer/parking_expert_bev lerobot_parkformer/parking_dagger1_bev
rm -rf "$OUT/train"
.venv/bin/lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json --policy.path="$CKPT" \
  --output_dir="$OUT/train" --seed=1000 > "$OUT/train.log" 2>&1
.venv/bin/parking-benchmark --policy "parkformer_bev_dagger1=$OUT/train/checkpoints/last/pretrained_model" \
  --train-dir "parkformer_bev_dagger1=$OUT/train" --quick --videos 1 --batch-size 16 --output-dir "$OUT/benchmark"
