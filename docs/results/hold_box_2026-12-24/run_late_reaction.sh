#!/usr/bin/env bash
# Session 50 (prereg addendum 62): mrdsl with the obstacle brake's 0.2 s reaction (mrdslr), street. Needs run_late.sh's
# /tmp/pf_mrdsl.
set -euo pipefail
cd /work/main
source .venv/bin/activate
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
rm -rf /tmp/pf_mrdslr && cp -r /tmp/pf_mrdsl /tmp/pf_mrdslr
python - /tmp/pf_mrdslr/config.json <<'PY'
import json, sys
cfg = json.load(open(sys.argv[1]))
assert cfg["obstacle_brake"] and cfg.get("obstacle_brake_reaction_s", 0.1) == 0.1
cfg["obstacle_brake_reaction_s"] = 0.2
json.dump(cfg, open(sys.argv[1], "w"), indent=4)
PY
t=$(date +%s)
parking-benchmark --policy mrdslr=/tmp/pf_mrdslr --scenarios parallel --videos 1 --batch-size 16 --workers 1 \
    --output-dir /tmp/bench_mrdslr_parallel --fresh > /tmp/bench_mrdslr_parallel.log 2>&1
echo "bench mrdslr parallel rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
