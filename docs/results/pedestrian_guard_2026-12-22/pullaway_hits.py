"""Do the guard's forced pull-aways end in the collisions it adds? (session 41, one-off diagnostic.)

python docs/results/pedestrian_guard_2026-12-22/pullaway_hits.py CKPT A_TABLE B_TABLE --scenario perpendicular \
    [--limit N] --json OUT
re-runs, with the guarded checkpoint CKPT (row B, ``pedestrian_guard="arc_resume"``), the runs that A (the same
network unguarded) does not end in a collision and B ends in one with a parked car or an obstacle, and records
per step which cars the resume forced to pull away (a first pedal decoded from the throttle bins). Per run it
reports how many steps were forced, how many steps before the collision the last one was, and whether the
pull-away check of session 41 (``guard.arc_blocked``, margin 0.1 m) would have refused that last pull-away at each
of ``CHECK_LENGTHS``. The re-runs are
checked against B's stored terminations (the same seeds give the same runs).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from paired import hit_kind, outcome  # noqa: E402
from rerun import rerun_setup  # noqa: E402

from gym_parking.features import OBS_BEV  # noqa: E402
from gym_parking.rig import BEV_CLASSES  # noqa: E402
from lerobot_parkformer.benchmark.runner import run_policy  # noqa: E402
from lerobot_parkformer.guard import arc_blocked  # noqa: E402
from lerobot_parkformer.modeling_parkformer import STEER_STATE_INDEX  # noqa: E402

CHECK_LENGTHS = (1.5, 3.0, 5.0)
"""Arc lengths (m) of the pull-away check (margin 0.1 m) tried on each run's last forced pull-away."""


def main() -> None:
    args, a, b, runs, lp = rerun_setup(
        lambda ra, rb: outcome(ra) != "collision" and hit_kind(rb) == "obstacle"
    )
    policy = lp.policy
    if policy.config.pedestrian_guard != "arc_resume":
        raise SystemExit(
            f"{args.ckpt}: pedestrian_guard is {policy.config.pedestrian_guard!r}, not 'arc_resume'"
        )
    forced_log: list[list[bool]] = []  # one entry per policy step: which rows the resume forced
    original_resume = policy._guard_resume
    original_generate = policy.model.generate

    def logging_generate(*gen_args, **gen_kwargs):
        go_first = gen_kwargs.get("go_first")
        if go_first is not None:
            forced_log[-1] = go_first.tolist()
        return original_generate(*gen_args, **gen_kwargs)

    cell_x, cell_y = policy.config.bev_spec.cell_centres()
    channels = [BEV_CLASSES.index("vehicle"), BEV_CLASSES.index("obstacle")]
    blocked_log: list[
        list[list[bool]]
    ] = []  # per step, per row: would the pull-away check refuse it, per length

    def logging_resume(batch, memory, action, held, generator):
        forced_log.append([False] * len(held))
        out = original_resume(batch, memory, action, held, generator)
        # Would pedestrian_guard_pullaway_check_m = each of CHECK_LENGTHS have refused the forced rows?
        entry = [[False] * len(CHECK_LENGTHS) for _ in range(len(held))]
        forced_rows = [i for i, f in enumerate(forced_log[-1]) if f]
        if forced_rows and OBS_BEV in batch:
            occupied = (policy.model.resample_bev(batch[OBS_BEV])[:, channels].amax(1) > 0.5).numpy()
            wheel = policy._raw_state_entry(batch, STEER_STATE_INDEX, "log").double().numpy()
            reverse = (out[:, 2] > 0.5).numpy()
            for i in forced_rows:
                one = (occupied[i : i + 1], cell_x, cell_y, wheel[i : i + 1], reverse[i : i + 1])
                entry[i] = [bool(arc_blocked(*one, length, 0.1)[0]) for length in CHECK_LENGTHS]
        blocked_log.append(entry)
        return out

    policy.model.generate = logging_generate
    policy._guard_resume = logging_resume
    records = run_policy(lp, runs, batch_size=len(runs))
    out = []
    for j, (run, rec) in enumerate(zip(runs, records, strict=True)):
        assert rec.termination == b[run.seed]["termination"], (run.seed, rec.termination)
        forced = np.array([step[j] for step in forced_log[: rec.steps]], dtype=bool)
        steps_forced = np.flatnonzero(forced)
        out.append(
            {
                "seed": run.seed,
                "slot": run.target_slot,
                "pose": run.start_pose_index,
                "a_outcome": outcome(a[run.seed]),
                "collided_with": b[run.seed]["collided_with"],
                "steps": rec.steps,
                "forced_steps": int(forced.sum()),
                "steps_from_last_forced_to_end": int(rec.steps - 1 - steps_forced[-1])
                if len(steps_forced)
                else None,
                "last_forced_check_blocks": dict(
                    zip(map(str, CHECK_LENGTHS), blocked_log[steps_forced[-1]][j], strict=True)
                )
                if len(steps_forced)
                else None,
            }
        )
        print(json.dumps(out[-1]))
    gaps = [o["steps_from_last_forced_to_end"] for o in out]
    summary = {
        "runs": len(out),
        "with_a_forced_pull_away": sum(g is not None for g in gaps),
        "last_forced_within_3s_of_the_hit": sum(g is not None and g <= 30 for g in gaps),
        "last_forced_refused_by_check_at_m": {
            str(length): sum(
                bool(o["last_forced_check_blocks"] and o["last_forced_check_blocks"][str(length)])
                for o in out
            )
            for length in CHECK_LENGTHS
        },
        "median_steps_from_last_forced_to_hit": float(np.median([g for g in gaps if g is not None]))
        if any(g is not None for g in gaps)
        else None,
    }
    print(summary)
    Path(args.json).write_text(json.dumps({"runs": out, "summary": summary}, indent=2))


if __name__ == "__main__":
    main()
