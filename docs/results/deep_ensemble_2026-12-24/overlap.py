"""How seed-specific the street's failures are: for benchmark tables of one scenario (json or json.gz, one row each,
the same protocol), how many runs fail in exactly k of them, and which fail in at least half.

    python docs/results/deep_ensemble_2026-12-24/overlap.py docs/results/guard_lookahead_2026-12-23/table_sm?gohl_parallel.json.gz \\
        docs/results/lane_end_round_2026-12-24/table_mr?s_parallel.json.gz
"""

from __future__ import annotations

import argparse
import collections
import gzip
import json


def one_row(path: str) -> tuple[str, str, dict]:
    """(scenario, row name, row) of a benchmark table with one scenario and one row (json or json.gz)."""
    table = json.load(gzip.open(path) if path.endswith(".gz") else open(path))
    scenario, block = next(iter(table["scenarios"].items()))
    name, row = next(iter(block["rows"].items()))
    return scenario, name, row


def failed_seeds(path: str) -> tuple[str, set[int]]:
    """(row name, seeds of its failed runs) of a one-row benchmark table."""
    _, name, row = one_row(path)
    return name, {r["seed"] for r in row["runs"] if not r["success"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tables", nargs="+")
    args = ap.parse_args()
    rows = dict(failed_seeds(p) for p in args.tables)
    count = collections.Counter(s for seeds in rows.values() for s in seeds)
    for name, seeds in rows.items():
        print(f"{name:10s} {len(seeds):3d} failed runs")
    hist = collections.Counter(count.values())
    print(
        f"{len(count)} runs fail in at least one of {len(rows)} rows; in exactly k rows:",
        dict(sorted(hist.items())),
    )
    half = sorted(s for s, k in count.items() if k >= len(rows) / 2)
    print(f"{len(half)} fail in at least half of them: {half}")


if __name__ == "__main__":
    main()
