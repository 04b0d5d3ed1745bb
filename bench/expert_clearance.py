"""How close does the expert drive to the parked cars and the kerb? The expert-clearance probe.

For every start (slot x start pose, the first repetition) of a scenario's protocol, the scripted expert drives the
run alone, and on every step the clearance of the car's outline to the static obstacles (parked cars, kerb,
planter: the expert's own ``ClearanceMap``) is read. Per start it reports the smallest clearance over the whole
run and over its first ``--early`` seconds (the opening manoeuvre), and, with ``--table`` (a benchmark
``table.json``), how many of that start's runs the table's first row ended in a collision, so the two can be set
side by side: a learned policy that lags the expert's steering by a few steps has little room where the expert
itself passes within a few decimetres of a parked car.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/expert_clearance.py --scenario parallel \\
        --table docs/results/start_side_2026-12-17/table_ahead_parallel.json.gz --output clearance_parallel.json

``--soft-clearance`` / ``--clearance-weight`` replace the parallel planner's soft-clearance cost (all its attempts;
``gym_parking.expert.expert.PARALLEL_PLANNER``) to see whether a more cautious cost moves the paths;
``--opening-margin M`` plans each path's first ``--opening-length`` metres with a hard clearance of M first
(``gym_parking.expert.with_opening_margin``).
"""

from __future__ import annotations

import argparse
import collections
import gzip
import json
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np


def read_table_collisions(path: Path, scenario: str) -> dict[tuple[int, int], list[int]]:
    """(slot, start pose) -> [collisions, runs] of the first row of a benchmark ``table.json`` (or ``.json.gz``)."""
    opener = gzip.open if path.suffix == ".gz" else open
    with opener(path, "rt") as f:
        table = json.load(f)
    rows = table["scenarios"][scenario]["rows"]
    runs = rows[next(iter(rows))]["runs"]
    out: dict[tuple[int, int], list[int]] = collections.defaultdict(lambda: [0, 0])
    for r in runs:
        key = (int(r["target_slot"]), int(r["start_pose_index"]))
        out[key][0] += r["termination"] == "collision"
        out[key][1] += 1
    return dict(out)


def expert_clearance(args: argparse.Namespace) -> dict[str, Any]:
    import gymnasium as gym

    import gym_parking  # noqa: F401
    from gym_parking.expert import ExpertConfig, ParkingExpert, with_opening_margin
    from gym_parking.expert.geometry import centre_to_rear, footprint_template
    from gym_parking.expert.planner import OPENING_LENGTH
    from lerobot_parkformer.benchmark.protocol import make_runs
    from lerobot_parkformer.benchmark.runner import GYM_IDS

    config = ExpertConfig()
    if args.soft_clearance is not None or args.clearance_weight is not None:
        changes = {}
        if args.soft_clearance is not None:
            changes["soft_clearance"] = args.soft_clearance
        if args.clearance_weight is not None:
            changes["clearance_weight"] = args.clearance_weight
        config = replace(config, parallel=tuple(replace(pc, **changes) for pc in config.parallel))
    if args.opening_margin is not None:
        if args.opening_length is None:
            args.opening_length = OPENING_LENGTH  # recorded in the result as used
        config = with_opening_margin(config, args.opening_margin, args.opening_length, (args.scenario,))
    collisions = read_table_collisions(Path(args.table), args.scenario) if args.table else {}
    t0 = time.perf_counter()
    # The benchmark's expert row's env: the protocol's world, no cameras (the clearance is geometry).
    env = gym.make(GYM_IDS[args.scenario], use_cameras=False, render_mode=None)
    dt = float(env.unwrapped.control_dt)
    early_steps = int(round(args.early / dt))
    starts = []
    try:
        for run in (r for r in make_runs(args.scenario) if r.repetition == 0):
            obs, _ = env.reset(seed=run.seed, options=run.reset_options())
            expert = ParkingExpert(config)
            expert.reset(env.unwrapped)
            outline = footprint_template(expert.params, spacing=0.1)
            clearance, info, done = [], {}, False
            while not done:
                ego = env.unwrapped.ego
                rear = centre_to_rear(ego.x, ego.y, ego.yaw, expert.params.rear_axle_offset)
                clearance.append(float(expert.cmap.pose_clearance(np.array([rear]), outline)[0]))
                obs, _, terminated, truncated, info = env.step(expert.act(obs))
                done = terminated or truncated
            c = np.array(clearance)
            key = (run.target_slot, run.start_pose_index)
            starts.append(
                {
                    "target_slot": run.target_slot,
                    "start_pose_index": run.start_pose_index,
                    "seed": run.seed,
                    "expert_termination": info.get("termination") or "timeout",
                    "min_clearance_m": round(float(c.min()), 3),
                    "min_clearance_early_m": round(float(c[:early_steps].min()), 3),
                    "table_collisions": collisions.get(key, [None, None])[0],
                    "table_runs": collisions.get(key, [None, None])[1],
                }
            )
    finally:
        env.close()
    return {
        "scenario": args.scenario,
        "early_s": args.early,
        "soft_clearance": args.soft_clearance,
        "clearance_weight": args.clearance_weight,
        "opening_margin": args.opening_margin,
        "opening_length": args.opening_length,
        "table": args.table,
        "wall_s": round(time.perf_counter() - t0, 1),
        "starts": starts,
    }


def summarize(result: dict[str, Any], tight: float) -> list[str]:
    """Lines: per start, then per slot the table's collisions at starts whose opening passes closer than
    ``tight`` against the others."""
    lines = ["slot pose  expert    min(m)  early(m)  table collisions"]
    groups: dict[tuple[int, bool], list[int]] = collections.defaultdict(lambda: [0, 0, 0])
    for s in result["starts"]:
        coll = "" if s["table_collisions"] is None else f"{s['table_collisions']}/{s['table_runs']}"
        lines.append(
            f"{s['target_slot']:4d} {s['start_pose_index']:4d}  {s['expert_termination']:9s}"
            f" {s['min_clearance_m']:6.2f}  {s['min_clearance_early_m']:8.2f}  {coll}"
        )
        if s["table_collisions"] is not None:
            g = groups[(s["target_slot"], s["min_clearance_early_m"] < tight)]
            g[0] += s["table_collisions"]
            g[1] += s["table_runs"]
            g[2] += 1
    for (slot, is_tight), (k, n, starts) in sorted(groups.items()):
        kind = f"< {tight} m" if is_tight else f">= {tight} m"
        lines.append(f"slot {slot}, opening clearance {kind}: {starts} starts, {k}/{n} table runs collided")
    lines.append(f"wall {result['wall_s']} s")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", choices=["perpendicular", "parallel"], default="parallel")
    parser.add_argument("--early", type=float, default=3.0, help="length of the opening manoeuvre, s")
    parser.add_argument(
        "--table", default=None, help="a benchmark table.json(.gz) to read collisions per start from"
    )
    parser.add_argument(
        "--tight", type=float, default=0.4, help="early clearance (m) below which an opening is tight"
    )
    parser.add_argument("--soft-clearance", type=float, default=None)
    parser.add_argument("--clearance-weight", type=float, default=None)
    parser.add_argument(
        "--opening-margin",
        type=float,
        default=None,
        help="plan with this hard clearance over each path's first --opening-length m first (with_opening_margin)",
    )
    parser.add_argument(
        "--opening-length", type=float, default=None, help="default: the planner's OPENING_LENGTH"
    )
    parser.add_argument("--output", default=None, help="write the per-start JSON here")
    args = parser.parse_args()
    if args.early <= 0:
        parser.error(f"--early must be > 0, got {args.early}")
    result = expert_clearance(args)
    print("\n".join(summarize(result, args.tight)))
    if args.output:
        Path(args.output).write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
