#!/usr/bin/env bash
# Session 53: the expert alone on the full protocol, without and with its speed limit near obstacles, both scenarios.
source docs/results/hold_box_2026-12-24/common.sh
for s in parallel perpendicular; do
  for v in 0.0 1.0; do
    t=$(date +%s)
    parking-benchmark --rows expert --scenarios $s --videos 0 --workers 1 \
        --expert-kwargs "{\"config\": {\"obstacle_slow_speed\": $v}}" --output-dir /tmp/bench_expert_slow${v}_$s --fresh \
        > /tmp/bench_expert_slow${v}_$s.log 2>&1
    echo "expert slow $v $s rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
  done
done
