#!/usr/bin/env bash
# Session 54 (addendum 75): the shipped copy's quick protocol (parking-demo --embedded parkformer_bev_stack_cpu)
# against the full-protocol rows it was copied from, run for run; smc2gohml against smd2gohml (lot); e2 against its
# two members (street). Output in analyse.out.
cd /work/main && source .venv/bin/activate
D=docs/results/shipped_stack_2026-12-24; E=docs/results/expert_limit_2026-12-24
source docs/results/pair.sh
python - $D/table_demo_stack_quick.json.gz $E/table_smd2gohml_perpendicular.json.gz $E/table_smd2gohl_parallel.json.gz <<'PY'
import gzip, json, sys
def runs(path, scenario):
    rows = json.load(gzip.open(path))["scenarios"][scenario]["rows"]
    return {name: {r["seed"]: r for r in row["runs"]} for name, row in rows.items()}
keys = ("termination", "final_pose", "elapsed_time")
for scenario, full, name in (("perpendicular", sys.argv[2], "smd2gohml"), ("parallel", sys.argv[3], "smd2gohl")):
    quick, ref = runs(sys.argv[1], scenario)["parkformer"], runs(full, scenario)[name]
    differ = [s for s in quick if any(quick[s][k] != ref[s][k] for k in keys)]
    print(f"{scenario}: {len(quick)} quick runs, {len(differ)} differ from {name}'s; parked {sum(r['success'] for r in quick.values())}")
PY
pair smd2gohml_smc2gohml_perpendicular $E/table_smd2gohml_perpendicular.json.gz $D/table_smc2gohml_perpendicular.json.gz
pair smd2gohl_e2_parallel $E/table_smd2gohl_parallel.json.gz $D/table_e2_parallel.json.gz
pair smc2gohl_e2_parallel $E/table_smc2gohl_parallel.json.gz $D/table_e2_parallel.json.gz
failures $D/table_e2_parallel.json.gz
