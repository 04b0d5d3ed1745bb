"""Reproduction check: does a benchmark table end every run as a stored table of the same row does?

python docs/results/pedestrian_guard_2026-12-22/same_runs.py STORED.json[.gz] NEW.json[.gz] [--atol 1e-6]
compares, seed by seed, the termination, the step count and the final pose (within --atol), prints how many runs
differ and the first few that do, and exits 1 when any differs.
"""

from __future__ import annotations

import argparse
import sys

from paired import load


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("stored")
    ap.add_argument("new")
    ap.add_argument("--atol", type=float, default=1e-6)
    args = ap.parse_args()
    a, b = load(args.stored), load(args.new)
    if set(a) != set(b):
        raise SystemExit("the two tables do not hold the same runs")
    differ = []
    for seed in sorted(a):
        ra, rb = a[seed], b[seed]
        same_pose = all(
            abs(x - y) <= args.atol for x, y in zip(ra["final_pose"], rb["final_pose"], strict=True)
        )
        if ra["termination"] != rb["termination"] or ra["steps"] != rb["steps"] or not same_pose:
            differ.append((seed, ra["termination"], ra["steps"], rb["termination"], rb["steps"]))
    print(f"{len(differ)} of {len(a)} runs differ")
    for seed, ta, sa, tb, sb in differ[:10]:
        print(f"  seed {seed}: stored {ta} at step {sa}, new {tb} at step {sb}")
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
