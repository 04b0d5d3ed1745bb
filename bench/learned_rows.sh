#!/usr/bin/env bash
# Train and benchmark the learned rows of the ablation table (docs/benchmark.md, "Results") on this machine.
#
#   bash bench/learned_rows.sh [STEPS] [OUT]      # default 1500 steps x batch 64 per row (the configs), OUT=outputs/learned_rows
#
# Every row uses the same camera-free BEV-GT dataset (record it first, about 7 minutes on 2 cores):
#   parking-dataset record --repo-id lerobot_parkformer/parking_expert_bev --episodes 1200 --bev --no-cameras \
#       --action-noise 0.1
# and the same budget (STEPS x 64 samples, seed 1000); each row is trained by its config in configs/ and then
# evaluated on the benchmark's quick protocol (48 held-out runs a scenario). Rows accumulate in OUT/benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
STEPS=${1:-1500}
OUT=${2:-outputs/learned_rows}
export HF_HUB_OFFLINE=1
mkdir -p "$OUT"
for row in parkformer_bev_cpu parkformer_bev_no_pedestrian_cpu parkformer_bev_target_concat_cpu e2e_style_bev_cpu; do
  dir="$OUT/$row"
  if [ ! -f "$dir/checkpoints/last/pretrained_model/model.safetensors" ]; then
    rm -rf "$dir"
    start=$(date +%s)
    .venv/bin/lerobot-train --config_path="configs/$row.json" --output_dir="$dir" --seed=1000 --steps="$STEPS" \
      --save_freq="$STEPS" > "$OUT/$row.train.log" 2>&1
    echo "$row: trained $STEPS steps in $(( $(date +%s) - start )) s" | tee -a "$OUT/wall_times.txt"
    cp "$OUT/$row.train.log" "$dir/train.log"
  fi
  .venv/bin/parking-benchmark --policy "$row=$dir/checkpoints/last/pretrained_model" --train-dir "$row=$dir" \
    --quick --videos 1 --output-dir "$OUT/benchmark" \
    --budget "$row=$STEPS steps x batch 64 ($(grep "^$row:" "$OUT/wall_times.txt" | tail -1 | cut -d' ' -f5) s on this CPU)"
done
