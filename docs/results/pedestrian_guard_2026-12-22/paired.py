"""Run-for-run outcome transitions of two benchmark rows on the same protocol (session 38's gd against the default).

python docs/results/pedestrian_guard_2026-12-22/paired.py A.json[.gz] B.json[.gz] [--json OUT]
prints the 3 x 3 table of terminations (A's row, B's column), pedestrian / obstacle hits on each side and the
exact two-sided sign test on the runs one side parks and the other does not.
"""

from __future__ import annotations

import argparse
import gzip
import json
from collections import Counter
from math import comb


def load(path: str) -> dict[int, dict]:
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        table = json.load(f)
    (scenario,) = table["scenarios"].values()
    (row,) = scenario["rows"].values()
    return {r["seed"]: r for r in row["runs"]}


def outcome(run: dict) -> str:
    if run["success"]:
        return "success"
    return "collision" if run["collision"] else "timeout"


def hit_kind(run: dict) -> str | None:
    if not run["collision"]:
        return None
    return "pedestrian" if any("ped" in str(c) for c in run["collided_with"]) else "obstacle"


def sign_test(wins: int, losses: int) -> float:
    n = wins + losses
    if n == 0:
        return 1.0
    k = min(wins, losses)
    return min(1.0, 2 * sum(comb(n, i) for i in range(k + 1)) / 2**n)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--json")
    args = ap.parse_args()
    a, b = load(args.a), load(args.b)
    if set(a) != set(b):
        raise SystemExit("the two tables do not hold the same runs")
    names = ("success", "collision", "timeout")
    table = Counter((outcome(a[s]), outcome(b[s])) for s in a)
    print("A \\ B      " + " ".join(f"{n:>10}" for n in names))
    for n in names:
        print(f"{n:<10} " + " ".join(f"{table[(n, m)]:>10}" for m in names))
    hits = {side: Counter(hit_kind(r) for r in rows.values()) for side, rows in (("A", a), ("B", b))}
    for side in ("A", "B"):
        print(f"{side}: pedestrian hits {hits[side]['pedestrian']}, obstacle hits {hits[side]['obstacle']}")
    b_wins = sum(table[(n, "success")] for n in names if n != "success")
    a_wins = sum(table[("success", n)] for n in names if n != "success")
    p = sign_test(b_wins, a_wins)
    print(f"runs B parks and A does not: {b_wins}; A parks and B does not: {a_wins}; sign test p {p:.3g}")
    if args.json:
        out = {
            "a": args.a,
            "b": args.b,
            "transitions": {f"{x}->{y}": table[(x, y)] for x in names for y in names},
            "pedestrian_hits": {s: hits[s]["pedestrian"] for s in hits},
            "obstacle_hits": {s: hits[s]["obstacle"] for s in hits},
            "b_parks_a_not": b_wins,
            "a_parks_b_not": a_wins,
            "sign_test_p": p,
        }
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
