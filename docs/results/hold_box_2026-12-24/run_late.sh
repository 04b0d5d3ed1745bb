#!/usr/bin/env bash
# Session 50 (prereg addendum 61): the late looser park hold (park_hold_late_steps 200, park_hold_late_yaw_deg 1.5)
# on mrds and smdgohl (street) and smdgohml (lot), the three at once.
set -euo pipefail
cd /work/main
source .venv/bin/activate
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
for base in mrds smdgohl smdgohml; do
  rm -rf /tmp/pf_${base}l && cp -r /tmp/pf_$base /tmp/pf_${base}l
  python - /tmp/pf_${base}l/config.json <<'PY'
import json, sys
cfg = json.load(open(sys.argv[1]))
assert cfg["park_hold"] and cfg.get("park_hold_yaw_deg", 0.5) == 0.5 and not cfg.get("park_hold_late_steps")
cfg["park_hold_late_steps"], cfg["park_hold_late_yaw_deg"] = 200, 1.5
json.dump(cfg, open(sys.argv[1], "w"), indent=4)
PY
done
bench() {
  name=$1; scenario=$2; t=$(date +%s)
  parking-benchmark --policy $name=/tmp/pf_$name --scenarios $scenario --videos 1 --batch-size 16 --workers 1 \
      --output-dir /tmp/bench_${name}_$scenario --fresh > /tmp/bench_${name}_$scenario.log 2>&1
  echo "bench $name $scenario rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
bench mrdsl parallel & bench smdgohll parallel & bench smdgohmll perpendicular & wait
