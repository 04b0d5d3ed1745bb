# Sourced by this folder's run_*.sh (session 50) and session 51's: the environment, copy_with and bench.
set -euo pipefail
cd /work/main
source .venv/bin/activate
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1

# copy_with NEW BASE JSON: /tmp/pf_NEW = a copy of /tmp/pf_BASE whose config.json has JSON's fields set; each of them
# must be at ParkformerConfig's default in BASE, and a setting of a rule (park_hold_*, obstacle_brake_*) needs that
# rule on (session 51 added fields of no rule, such as ensemble_paths).
copy_with() {
  rm -rf /tmp/pf_$1 && cp -r /tmp/pf_$2 /tmp/pf_$1
  python - /tmp/pf_$1/config.json "$3" <<'PY'
import dataclasses, json, sys
from lerobot_parkformer.configuration_parkformer import ParkformerConfig
fields = {f.name: f for f in dataclasses.fields(ParkformerConfig)}
cfg, updates = json.load(open(sys.argv[1])), json.loads(sys.argv[2])
for k in updates:
    f = fields[k]
    default = f.default_factory() if f.default is dataclasses.MISSING else f.default
    assert cfg.get(k, default) == default, (k, cfg.get(k))
    rule = next((r for r in ("park_hold", "obstacle_brake") if k.startswith(r + "_")), None)
    assert rule is None or cfg.get(rule), (k, rule)
cfg.update(updates)
json.dump(cfg, open(sys.argv[1], "w"), indent=4)
PY
}

# The shipped stack's config fields (parkformer_bev_stack_cpu, session 54: smd2gohml's), as copy_with's JSON; sessions
# 54-56 put each new network under them with `copy_with NEW BASE "$STACK_FIELDS"`.
STACK_FIELDS='{"decoding": "steer_mean", "pedestrian_guard": "arc_resume", "pedestrian_guard_unstall_steps": 10,
  "pedestrian_guard_lookahead_m": 2.0, "obstacle_brake": true, "park_hold": true, "mirror_ensemble": true}'

# bench NAME SCENARIO: the full protocol on /tmp/pf_NAME into /tmp/bench_NAME_SCENARIO, one line when done.
bench() {
  name=$1; scenario=$2; t=$(date +%s)
  parking-benchmark --policy $name=/tmp/pf_$name --scenarios $scenario --videos 1 --batch-size 16 --workers 1 \
      --output-dir /tmp/bench_${name}_$scenario --fresh > /tmp/bench_${name}_$scenario.log 2>&1
  echo "bench $name $scenario rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
