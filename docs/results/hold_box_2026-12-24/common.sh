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

# finetune NAME FROM LR DATA STEPS SEED: the shipped stack's fine-tune recipe (configs/parkformer_bev_dagger_cpu.json,
# hold weight 1, steer-change weight 3, mirror augmentation 0.5; warm-up 200, cosine to zero) from the weights at FROM,
# peak lr LR, on lerobot_parkformer/DATA, STEPS steps, data-order seed SEED, into /tmp/pf_NAME with its log in
# /tmp/s57/train_NAME.log (session 57's scripts). Arguments after SEED go to lerobot-train as they are (session 59).
finetune() {
  local n=$1 t; t=$(date +%s)
  rm -rf /tmp/pf_$n && mkdir -p /tmp/s57
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json --policy.path=$2 --policy.optimizer_lr=$3 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
    --dataset.repo_id=lerobot_parkformer/$4 --steps=$5 --save_freq=$5 --output_dir=/tmp/pf_$n --seed=$6 \
    "${@:7}" > /tmp/s57/train_$n.log 2>&1
  echo "train $n rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}

# stack_rows P: the trained pair /tmp/pf_P-d, /tmp/pf_P-c under the shipped stack's fields (rows sPdgohml,
# sPcgohml), street side by side, then lot side by side, full protocol (session 57's scripts).
stack_rows() {
  local s
  for s in d c; do
    rm -rf /tmp/pf_$1$s && cp -r /tmp/pf_$1-$s/checkpoints/last/pretrained_model /tmp/pf_$1$s
    copy_with s$1${s}gohml $1$s "$STACK_FIELDS"
  done
  bench s$1dgohml parallel & bench s$1cgohml parallel & wait
  bench s$1dgohml perpendicular & bench s$1cgohml perpendicular & wait
}
