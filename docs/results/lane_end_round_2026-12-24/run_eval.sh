#!/usr/bin/env bash
# Session 49 (prereg addendum 58): ml-c and ml-d under the stack with the lot-only ensemble (smdgohml's config
# fields on their weights: mlcs, mlds), both scenarios, full protocol, two at a time. Needs run_round.sh's outputs.
set -euo pipefail
cd /work/main
source .venv/bin/activate
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
for n in c d; do python docs/results/lane_end_round_2026-12-24/make_stack.py /tmp/pf_ml$n/checkpoints/last/pretrained_model /tmp/pf_ml${n}s; done
bench() {
  name=$1; scenario=$2; t=$(date +%s)
  parking-benchmark --policy $name=/tmp/pf_$name --scenarios $scenario --videos 1 --batch-size 16 --workers 1 \
      --output-dir /tmp/bench_${name}_$scenario --fresh > /tmp/bench_${name}_$scenario.log 2>&1
  echo "bench $name $scenario rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
bench mlds parallel & bench mlcs parallel & wait
bench mlds perpendicular & bench mlcs perpendicular & wait
