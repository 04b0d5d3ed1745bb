"""``parking-expert``: run the scripted expert on a seed sweep and print SR / PE / OE / CR.

Examples::

    parking-expert --scenario both --episodes 200            # the acceptance sweep (snapped controls)
    parking-expert --scenario parallel --episodes 20 --seed 1000 --max-pedestrians 0 --no-snap -v
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

from .expert import run_expert_episodes, summarize


def _fmt(x: float, spec: str) -> str:
    return "n/a" if isinstance(x, float) and math.isnan(x) else format(x, spec)


def print_summary(scenario: str, s: dict, wall: float) -> None:
    """Human-readable report of one scenario's ``summarize`` output."""
    n = s["episodes"]
    print(f"== {scenario}: {n} episodes ({wall:.0f} s wall)")
    print(
        f"  SR {s['success_rate']:.1f} %   CR {s['collision_rate']:.1f} %   timeout {s['timeout_rate']:.1f} %"
        f"   out of map {s['out_of_map_rate']:.1f} %"
    )
    print(
        f"  PE {_fmt(s['position_error'], '.3f')} m   OE {_fmt(s['orientation_error'], '.3f')} deg (means over "
        f"successes)   within 0.5 m & 0.5 deg: {s['within_target']:.1f} % of episodes"
    )
    print(
        f"  parking time {_fmt(s['parking_time'], '.1f')} s   planning {s['plan_ms_mean']:.0f} ms mean / "
        f"{s['plan_ms_p95']:.0f} p95 / {s['plan_ms_max']:.0f} max   act {s['step_ms_mean']:.2f} ms/step   "
        f"held for pedestrians {s['hold_steps_mean']:.1f} steps/episode"
    )
    for f in s["failures"]:
        print(
            f"  FAIL seed {f['seed']}: {f['termination']} (PE {f['pe']:.2f} m, OE {f['oe']:.2f} deg"
            + (f", hit {'/'.join(f['collided_with'])}" if f["collided_with"] else "")
            + ")"
        )
    for f in s["imprecise"]:
        print(f"  IMPRECISE seed {f['seed']}: PE {f['pe']:.3f} m, OE {f['oe']:.3f} deg")


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``parking-expert``; returns the process exit code (0)."""
    p = argparse.ArgumentParser(prog="parking-expert", description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", choices=("perpendicular", "parallel", "both"), default="both")
    p.add_argument("--episodes", type=int, default=200, help="episodes per scenario")
    p.add_argument("--seed", type=int, default=0, help="first seed; episode k uses seed + k")
    p.add_argument("--max-pedestrians", type=int, default=4)
    p.add_argument("--slot-split", choices=("train", "eval", "all"), default="all")
    p.add_argument(
        "--snap",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="snap controls to the dataset's action bins (what the recorder executes); default on",
    )
    p.add_argument("--json", help="also write the summaries and per-episode records to this JSON file")
    p.add_argument("-v", "--verbose", action="store_true", help="one line per episode")
    args = p.parse_args(argv)

    scenarios = ("perpendicular", "parallel") if args.scenario == "both" else (args.scenario,)
    out = {}
    for sc in scenarios:
        t0 = time.perf_counter()
        recs = run_expert_episodes(
            sc,
            args.episodes,
            args.seed,
            max_pedestrians=args.max_pedestrians,
            slot_split=args.slot_split,
            snap=True if args.snap else None,
            progress=args.verbose,
        )
        s = summarize(recs)
        print_summary(sc, s, time.perf_counter() - t0)
        out[sc] = {"summary": s, "episodes": [r.__dict__ for r in recs]}
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"args": vars(args), **out}, f, indent=1)
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
