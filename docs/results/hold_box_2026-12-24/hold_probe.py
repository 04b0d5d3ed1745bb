"""Would a looser park hold have stopped a benchmark table's timed-out runs? Re-drives them and says.

For each timed-out run (``--terminations``: or collided) of a street or lot benchmark table (json or json.gz, one row), the checkpoint drives it again
from the protocol's seed (``bench/labelled_rollouts.py``'s loop, so the run is the table's, bit for bit) and every
step's pose is compared with the run's slot pose: the first step at which the car's centre lies within ``--radius``
m of the slot centre, |speed| <= ``--speed`` m/s and the heading within Y deg of the slot axis (either way round),
for each Y of ``--yaw``. The park hold (``park_hold``, ``docs/policy.md``) brakes such a car to a stop inside the
world's tolerances, so a run with such a step parks under a hold of that yaw; nothing changes before that step. The
printed heading error is what the run's OE would be. Session 50 (addendum 60 of
``docs/results/pedestrian_round_2026-12-20/prereg.md``):

    PYTHONPATH=bench python docs/results/hold_box_2026-12-24/hold_probe.py /tmp/pf_mrds \\
        /tmp/bench_mrds_parallel/table.json --yaw 0.5,1,1.5,2,3
"""

from __future__ import annotations

import argparse
import gzip
import json
import math
from pathlib import Path


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path)
    p.add_argument("table", help="the checkpoint's benchmark table (json or json.gz, one scenario, one row)")
    p.add_argument("--radius", type=float, default=0.3, help="the hold's radius, m (park_hold_radius_m)")
    p.add_argument("--speed", type=float, default=0.5, help="the hold's speed bound, m/s (park_hold_speed)")
    p.add_argument("--yaw", default="0.5,1,1.5,2,3", help="heading bounds to test, deg, comma-separated")
    p.add_argument(
        "--from-step",
        type=int,
        default=0,
        help="only steps from this one on count (park_hold_late_steps: the looser bound from that step)",
    )
    p.add_argument(
        "--terminations",
        default="timeout",
        help="which failed runs to re-drive, comma-separated (timeout,collision)",
    )
    p.add_argument("--json", default=None, help="also write the per-run findings here")
    args = p.parse_args()
    from labelled_rollouts import labelled_runs

    from lerobot_parkformer.benchmark.protocol import make_runs

    yaws = [float(v) for v in args.yaw.split(",")]
    opener = gzip.open if args.table.endswith(".gz") else open
    with opener(args.table, "rt") as fh:
        table = json.load(fh)
    scenario, block = next(iter(table["scenarios"].items()))
    runs = next(iter(block["rows"].values()))["runs"]
    n_runs = len(make_runs(scenario))
    found: dict[str, dict] = {}
    for index, r in enumerate(runs):
        if r["termination"] not in args.terminations.split(","):
            continue
        lr = next(labelled_runs(args.checkpoint, scenario, every=n_runs, offset=index))
        if lr.termination != r["termination"]:
            raise SystemExit(
                f"run {index} ended {lr.termination} on re-driving, the table says {r['termination']}"
            )
        sx, sy, syaw = r["slot_pose"]
        # every step inside the radius and the speed bound, whatever the heading: [step, distance m, heading deg]
        near = []
        for step, ((x, yy, yaw), v) in enumerate(zip(lr.pose, lr.speed, strict=True)):
            err = abs((yaw - syaw + math.pi) % (2 * math.pi) - math.pi)
            err = math.degrees(min(err, math.pi - err))
            if math.hypot(x - sx, yy - sy) <= args.radius and abs(v) <= args.speed:
                near.append([step, round(math.hypot(x - sx, yy - sy), 3), round(err, 3)])
        first: dict[str, list[float] | None] = {}
        for y in yaws:
            first[str(y)] = next((n for n in near if n[0] >= args.from_step and n[2] <= y), None)
        found[str(index)] = {**first, "near_steps": near}
        print(
            f"run {index:3d} slot {r['target_slot']} pose {r['start_pose_index']:2d}: "
            + "  ".join(
                f"{y} deg: " + ("-" if f is None else f"step {f[0]} PE {f[1]:.2f} OE {f[2]:.2f}")
                for y, f in first.items()
            ),
            flush=True,
        )
    for y in yaws:
        held = [f[str(y)] for f in found.values() if f[str(y)] is not None]
        # a held car parks about 11 steps later (a stop from <= 0.5 m/s, then the world's 1 s hold): in time
        # only if that is before the 30 s (300-step) timeout
        print(
            f"yaw {y} deg: {len(held)} of {len(found)} runs held, {sum(f[0] + 11 < 300 for f in held)} in time"
        )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(
                {"table": args.table, "radius": args.radius, "speed": args.speed, "runs": found}, fh, indent=1
            )


if __name__ == "__main__":
    main()
