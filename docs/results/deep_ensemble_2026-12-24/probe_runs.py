"""Re-drive the failed runs of a benchmark table with another checkpoint and print what each ends in.

The runs are batched by themselves (up to 16 at a time), so a run need not be bit for bit the one a full-protocol
table would hold; it is a probe, not a table. Session 51 (addendum 65 of
``docs/results/pedestrian_round_2026-12-20/prereg.md``):

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python docs/results/deep_ensemble_2026-12-24/probe_runs.py \\
        /tmp/pf_edcr /tmp/bench_edc_parallel/table.json
"""

from __future__ import annotations

import argparse

from overlap import failed_seeds, one_row  # this folder's table reader (the script's folder is on sys.path)

from lerobot_parkformer.benchmark.protocol import make_runs
from lerobot_parkformer.benchmark.runner import load_policy, run_policy


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint")
    ap.add_argument("table", help="a benchmark table (json or json.gz, one scenario, one row)")
    args = ap.parse_args()
    scenario, _, _ = one_row(args.table)
    _, failed = failed_seeds(args.table)
    runs = [r for r in make_runs(scenario) if r.seed in failed]
    records = run_policy(load_policy(args.checkpoint, scenario), runs, batch_size=16)
    ends = {run.seed: rec.termination for run, rec in zip(runs, records, strict=True)}
    parked = sum(end == "success" for end in ends.values())
    print(f"{args.checkpoint}: parks {parked} of the {len(ends)} failed runs; {ends}")


if __name__ == "__main__":
    main()
