"""Does a ParkFormer checkpoint keep its own steer when the expert turns the wheel? The steer lock-in probe.

Protocol runs with the policy driving alone while the expert labels every step (the DAgger driver, expert share 0,
the loop of ``bench/labelled_rollouts.py``). A *steer change* is a step on which the expert's steer label is at
least ``--change`` (of the [-1, 1] range) away from the steer the policy executed on the step before, while on that
step before the policy still agreed with the label (within ``--agree``): the expert asks for a new wheel position
where the policy was following it. On each such step the probe reads whether the policy

- **kept** its previous steer (moved it by less than ``--keep``): the copycat response of a network that reads its
  own steer angle back from the ego state and repeats it;
- **followed** the label (within ``--agree``), at once or within ``--window`` steps (the lag, in steps).

A network without the steer angle in its ego state (``--policy.ego_state_indices='[0,1,3]'``) cannot copy it; the
probe compares the two on the same runs.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/steer_lag.py lerobot_parkformer/pretrained/parkformer_bev_dagger6_cpu \\
        --scenario parallel --every 8

Prints a summary and writes JSON with ``--output``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

CHANGE = 0.5
"""Steer distance (of the [-1, 1] range) between the expert's label and the policy's last steer that counts as the
expert asking for a change."""
AGREE = 0.3
"""Steer distance within which the policy's steer agrees with the label (the start probe's tolerance)."""
KEEP = 0.1
"""A policy steer that moved less than this from its previous step counts as kept."""
WINDOW = 10
"""Steps (1 s) within which a followed change must be followed."""


def steer_lock_stats(
    label: np.ndarray,
    action: np.ndarray,
    change: float = CHANGE,
    agree: float = AGREE,
    keep: float = KEEP,
    window: int = WINDOW,
) -> dict[str, Any]:
    """Count the expert's steer changes in one run and how the policy answered them.

    A change is counted once, on its first step (the policy agreed with the label on the step before); the steps
    it then lags behind are read from ``lags``, not counted as more changes.

    label, action: (T, 3) the expert's labels and the policy's executed controls (throttle/brake, steer, reverse).

    Returns {"steps", "steer_agree" (steps with |policy - label| steer < ``agree``), "changes", "kept", "followed"
    (within ``window`` steps, the change step included), "lags" (list: steps from the change to the first agreeing
    step, 0 = at once, for the followed changes)}.
    """
    label = np.asarray(label, dtype=np.float64)
    action = np.asarray(action, dtype=np.float64)
    if label.ndim != 2 or label.shape != action.shape or label.shape[1] < 2:
        raise ValueError(
            f"expected label and action of the same shape (T, 3), got {label.shape} and {action.shape}"
        )
    steer_l, steer_a = label[:, 1], action[:, 1]
    agrees = np.abs(steer_a - steer_l) < agree
    out: dict[str, Any] = {
        "steps": int(len(label)),
        "steer_agree": int(agrees.sum()),
        "changes": 0,
        "kept": 0,
        "followed": 0,
        "lags": [],
    }
    for t in range(1, len(label)):
        if not agrees[t - 1] or abs(steer_l[t] - steer_a[t - 1]) < change:
            continue
        out["changes"] += 1
        out["kept"] += int(abs(steer_a[t] - steer_a[t - 1]) < keep)
        hits = np.flatnonzero(agrees[t : t + window])
        if hits.size:
            out["followed"] += 1
            out["lags"].append(int(hits[0]))
    return out


def merge(stats: list[dict[str, Any]]) -> dict[str, Any]:
    """Sum the counts of several runs' ``steer_lock_stats`` (lags concatenated)."""
    total: dict[str, Any] = {"steps": 0, "steer_agree": 0, "changes": 0, "kept": 0, "followed": 0, "lags": []}
    for s in stats:
        for k in ("steps", "steer_agree", "changes", "kept", "followed"):
            total[k] += s[k]
        total["lags"].extend(s["lags"])
    return total


def steer_lag_probe(args: argparse.Namespace) -> dict[str, Any]:
    from labelled_rollouts import labelled_runs

    t0 = time.perf_counter()
    outcomes: dict[str, int] = {}
    per_run = []
    for lr in labelled_runs(args.checkpoint, args.scenario, args.quick, args.every, args.offset):
        outcomes[lr.termination] = outcomes.get(lr.termination, 0) + 1
        s = steer_lock_stats(lr.label, lr.action, args.change, args.agree, args.keep, args.window)
        per_run.append({"seed": lr.run.seed, "termination": lr.termination, **s})
    total = merge(per_run)
    lags = np.array(total["lags"])
    n = max(total["changes"], 1)
    summary = {
        "steer_agree_pct": round(100 * total["steer_agree"] / max(total["steps"], 1), 2),
        "changes": total["changes"],
        "kept_pct": round(100 * total["kept"] / n, 2),
        "followed_pct": round(100 * total["followed"] / n, 2),
        "followed_at_once_pct": round(100 * int((lags == 0).sum()) / n, 2),
        "median_lag_steps": float(np.median(lags)) if lags.size else None,
    }
    print(
        f"{args.checkpoint} {args.scenario}: {len(per_run)} runs {outcomes}; steer agrees with the expert on "
        f"{summary['steer_agree_pct']} % of {total['steps']} steps; {total['changes']} steer changes asked by the "
        f"expert: the policy kept its steer on {summary['kept_pct']} %, followed at once on "
        f"{summary['followed_at_once_pct']} %, within {args.window} steps on {summary['followed_pct']} % "
        f"(median lag {summary['median_lag_steps']} steps)"
    )
    return {
        "checkpoint": str(args.checkpoint),
        "scenario": args.scenario,
        "every": args.every,
        "thresholds": {"change": args.change, "agree": args.agree, "keep": args.keep, "window": args.window},
        "outcomes": outcomes,
        "summary": summary,
        "wall_s": round(time.perf_counter() - t0, 1),
        "runs": per_run,
    }


def main(argv: list[str] | None = None) -> None:
    from labelled_rollouts import add_run_arguments

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path)
    add_run_arguments(p, "parallel")
    p.add_argument("--change", type=float, default=CHANGE)
    p.add_argument("--agree", type=float, default=AGREE)
    p.add_argument("--keep", type=float, default=KEEP)
    p.add_argument("--window", type=int, default=WINDOW)
    p.add_argument("--output", type=Path, help="write the result as JSON here")
    args = p.parse_args(argv)
    result = steer_lag_probe(args)
    if args.output:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
