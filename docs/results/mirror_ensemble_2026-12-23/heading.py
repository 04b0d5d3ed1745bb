"""Signed heading errors of benchmark rows, and a paired test of |heading error| between two rows (addendum 37).

python docs/results/mirror_ensemble_2026-12-23/heading.py A.json[.gz] B.json[.gz] [--json OUT]

Per row: OE (mean |heading error| over successes), the signed mean (car yaw minus slot yaw against the nearer slot
direction, deg) and its share of negative runs, per start pose. Paired: on the runs both rows park, the Wilcoxon
signed-rank test of |error| (B against A; normal approximation with the tie correction, two-sided), the median
difference, and PE the same way.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np


def load(path: str) -> dict[int, dict]:
    """The one row of a benchmark table (one scenario), as {seed: run record}."""
    from lerobot_parkformer.benchmark.compare import load_row

    _, scenarios = load_row(path)
    (entry,) = scenarios.values()
    return {r["seed"]: r for r in entry["row"]["runs"]}


def signed_error_deg(run: dict) -> float:
    e = (run["final_pose"][2] - run["slot_pose"][2] + math.pi) % (2 * math.pi) - math.pi
    if abs(e) > math.pi / 2:
        e = (e + 2 * math.pi) % (2 * math.pi) - math.pi
    return math.degrees(e)


def wilcoxon(d: np.ndarray) -> tuple[float, float]:
    """(W+ - n(n+1)/4 as a z score, two-sided p) of paired differences d, zeros dropped."""
    d = d[d != 0]
    n = d.size
    if n == 0:
        return 0.0, 1.0
    a = np.abs(d)
    order = np.argsort(a, kind="mergesort")
    ranks = np.empty(n)
    sorted_a = a[order]
    i = 0
    tie_term = 0.0
    while i < n:
        j = i
        while j + 1 < n and sorted_a[j + 1] == sorted_a[i]:
            j += 1
        ranks[order[i : j + 1]] = (i + j) / 2 + 1
        t = j - i + 1
        tie_term += t**3 - t
        i = j + 1
    w_plus = ranks[d > 0].sum()
    mean = n * (n + 1) / 4
    var = n * (n + 1) * (2 * n + 1) / 24 - tie_term / 48
    z = (w_plus - mean) / math.sqrt(var)
    return z, math.erfc(abs(z) / math.sqrt(2))


def describe(runs: dict[int, dict]) -> dict:
    ok = [r for r in runs.values() if r["success"]]
    e = np.array([signed_error_deg(r) for r in ok])
    per_pose = {}
    for p in sorted({r["start_pose_index"] for r in ok}):
        ep = np.array([signed_error_deg(r) for r in ok if r["start_pose_index"] == p])
        per_pose[p] = {
            "n": int(ep.size),
            "signed_mean": float(ep.mean()),
            "abs_mean": float(np.abs(ep).mean()),
        }
    return {
        "successes": len(ok),
        "OE": float(np.abs(e).mean()),
        "OE_median": float(np.median(np.abs(e))),
        "signed_mean": float(e.mean()),
        "signed_se": float(e.std(ddof=1) / math.sqrt(e.size)),
        "share_negative": float((e < 0).mean()),
        "PE": float(np.mean([r["position_error"] for r in ok])),
        "per_start_pose": per_pose,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--json")
    args = p.parse_args()
    a, b = load(args.a), load(args.b)
    if set(a) != set(b):
        raise SystemExit("the two rows are not on the same protocol runs")
    both = [s for s in a if a[s]["success"] and b[s]["success"]]
    d_oe = np.array([abs(signed_error_deg(b[s])) - abs(signed_error_deg(a[s])) for s in both])
    d_pe = np.array([b[s]["position_error"] - a[s]["position_error"] for s in both])
    z_oe, p_oe = wilcoxon(d_oe)
    z_pe, p_pe = wilcoxon(d_pe)
    out = {
        "a": {"path": args.a, **describe(a)},
        "b": {"path": args.b, **describe(b)},
        "paired_on_both_parked": {
            "n": len(both),
            "abs_heading_error_b_minus_a": {
                "mean": float(d_oe.mean()),
                "median": float(np.median(d_oe)),
                "wilcoxon_z": z_oe,
                "p": p_oe,
            },
            "position_error_b_minus_a": {
                "mean": float(d_pe.mean()),
                "median": float(np.median(d_pe)),
                "wilcoxon_z": z_pe,
                "p": p_pe,
            },
        },
    }
    print(json.dumps(out, indent=2))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
