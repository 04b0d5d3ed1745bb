"""Street slot 5's successes per start pose, one Markdown row per benchmark table.

    python docs/results/lane_ahead_2026-12-21/slot5_poses.py NAME=TABLE [NAME=TABLE ...]

TABLE is a ``parking-benchmark`` ``table.json`` (or its ``.json.gz`` copy) with a parallel scenario and one row.
"""

from __future__ import annotations

import gzip
import json
import sys
from collections import defaultdict


def slot5_counts(path: str) -> dict[int, tuple[int, int]]:
    """start pose index -> (successes, runs) at street slot 5."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        table = json.load(f)
    rows = table["scenarios"]["parallel"]["rows"]
    if len(rows) != 1:
        raise SystemExit(f"{path}: expected one row, found {list(rows)}")
    counts: dict[int, list[int]] = defaultdict(lambda: [0, 0])
    for run in next(iter(rows.values()))["runs"]:
        if run["target_slot"] == 5:
            counts[run["start_pose_index"]][0] += int(run["success"])
            counts[run["start_pose_index"]][1] += 1
    return {k: (v[0], v[1]) for k, v in sorted(counts.items())}


def main(argv: list[str]) -> None:
    named = [a.split("=", 1) for a in argv]
    tables = {name: slot5_counts(path) for name, path in named}
    poses = sorted({p for c in tables.values() for p in c})
    print("| row | " + " | ".join(f"p{p}" for p in poses) + " | slot 5 |")
    print("|---" * (len(poses) + 2) + "|")
    for name, c in tables.items():
        total = sum(s for s, _ in c.values())
        print(f"| {name} | " + " | ".join(str(c[p][0]) for p in poses) + f" | {total} |")


if __name__ == "__main__":
    main(sys.argv[1:])
