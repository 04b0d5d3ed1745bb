"""Re-drive chosen protocol runs (by seed) of a scenario with a checkpoint, batched; print each outcome."""
import json, sys
from lerobot_parkformer.benchmark.protocol import make_runs
from lerobot_parkformer.benchmark.runner import load_policy, run_policy
ckpt, table = sys.argv[1], sys.argv[2]
t = json.load(open(table))
sc = next(iter(t["scenarios"]))
failed = {r["seed"] for r in next(iter(t["scenarios"][sc]["rows"].values()))["runs"] if not r["success"]}
runs = [r for r in make_runs(sc) if r.seed in failed]
lp = load_policy(ckpt, sc)
recs = run_policy(lp, runs, batch_size=16)
out = {r.seed: rec.termination for r, rec in zip(runs, recs)}
print(ckpt, sum(v == "success" for v in out.values()), "of", len(out), "parked:", out)
