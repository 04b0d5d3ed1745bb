#!/usr/bin/env bash
# One DAgger round for the GT-BEV ParkFormer (docs/benchmark.md, "Results (session 3)" and "(session 4)"):
#
#   bash bench/dagger_round.sh ROUND CHECKPOINT [EXPERT_SHARE] [STEPS] [OUT]
#
# 1. the policy CHECKPOINT drives 600 train-split episodes (seeds 4000 + 1000 * ROUND onwards), a share
#    EXPERT_SHARE of the steps executed by the expert, every frame labelled by the expert
#    (parking-dataset record --dagger) -> lerobot_parkformer/parking_dagger<ROUND>_bev;
# 2. the expert dataset lerobot_parkformer/parking_expert_bev (record it first, see docs/dataset.md) and the DAgger
#    datasets of rounds 1..ROUND are combined into lerobot_parkformer/parking_expert_dagger<ROUND>_bev;
# 3. CHECKPOINT is fine-tuned on the combination for STEPS steps x 64 (configs/parkformer_bev_dagger_cpu.json);
# 4. the result is evaluated on the benchmark's quick protocol.
# The shipped rounds: 1 = parkformer_bev_cpu, share 0.5, 1000 steps (-> parkformer_bev_dagger1_cpu);
# 2 = parkformer_bev_dagger1_cpu, 0.5, 700; 3 = the round-2 result, 0.3, 1500 (-> parkformer_bev_dagger3_cpu).
# Datasets go to $HF_LEROBOT_HOME (LeRobot's cache), training output and the table to OUT (default
# outputs/dagger<ROUND>).
set -euo pipefail
cd "$(dirname "$0")/.."
ROUND=${1:?usage: bench/dagger_round.sh ROUND CHECKPOINT [EXPERT_SHARE] [STEPS] [OUT]}
CKPT=${2:?usage: bench/dagger_round.sh ROUND CHECKPOINT [EXPERT_SHARE] [STEPS] [OUT]}
SHARE=${3:-0.5}
STEPS=${4:-1000}
OUT=${5:-outputs/dagger$ROUND}
export HF_HUB_OFFLINE=1
SOURCES=(lerobot_parkformer/parking_expert_bev)
for ((r = 1; r <= ROUND; r++)); do SOURCES+=("lerobot_parkformer/parking_dagger${r}_bev"); done
mkdir -p "$OUT"
.venv/bin/parking-dataset record --repo-id "lerobot_parkformer/parking_dagger${ROUND}_bev" --episodes 600 --bev \
  --no-cameras --seed $((4000 + 1000 * ROUND)) --dagger "$CKPT" --dagger-expert-share "$SHARE" --no-progress
.venv/bin/parking-dataset combine --repo-id "lerobot_parkformer/parking_expert_dagger${ROUND}_bev" --overwrite \
  --sources "${SOURCES[@]}"
rm -rf "$OUT/train"
.venv/bin/lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json --policy.path="$CKPT" \
  --dataset.repo_id="lerobot_parkformer/parking_expert_dagger${ROUND}_bev" --steps="$STEPS" --save_freq="$STEPS" \
  --output_dir="$OUT/train" --seed=1000 > "$OUT/train.log" 2>&1
.venv/bin/parking-benchmark --policy "parkformer_bev_dagger${ROUND}=$OUT/train/checkpoints/last/pretrained_model" \
  --train-dir "parkformer_bev_dagger${ROUND}=$OUT/train" --quick --videos 1 --batch-size 16 --output-dir "$OUT/benchmark"
