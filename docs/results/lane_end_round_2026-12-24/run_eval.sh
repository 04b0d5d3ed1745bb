#!/usr/bin/env bash
# Session 49 (prereg addendum 58): ml-c and ml-d under the stack with the lot-only ensemble (smdgohml's config
# fields on their weights: mlcs, mlds), both scenarios, full protocol, two at a time. Needs run_round.sh's outputs.
# With the argument mr: run_round.sh rm's fine-tunes (mrcs, mrds; addendum 59).
set -euo pipefail
cd /work/main
source .venv/bin/activate
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
P=${1:-ml}
for n in c d; do python docs/results/lane_end_round_2026-12-24/make_stack.py /tmp/pf_$P$n/checkpoints/last/pretrained_model /tmp/pf_$P${n}s; done
bench() {
  name=$1; scenario=$2; t=$(date +%s)
  parking-benchmark --policy $name=/tmp/pf_$name --scenarios $scenario --videos 1 --batch-size 16 --workers 1 \
      --output-dir /tmp/bench_${name}_$scenario --fresh > /tmp/bench_${name}_$scenario.log 2>&1
  echo "bench $name $scenario rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
bench ${P}ds parallel & bench ${P}cs parallel & wait
bench ${P}ds perpendicular & bench ${P}cs perpendicular & wait
