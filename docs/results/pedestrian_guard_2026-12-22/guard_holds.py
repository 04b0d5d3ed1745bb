"""Who holds the car in row gd's timeouts: the guard, or the network itself (session 38, one-off diagnostic).

python docs/results/pedestrian_guard_2026-12-22/guard_holds.py CKPT A_TABLE B_TABLE --scenario perpendicular \
    [--limit N] --json OUT
re-runs, with the guarded checkpoint CKPT, the runs that A (the default) parks and B (gd) times out, and records
per step whether the guard replaced the pedal, what the network decoded, the speed and the nearest walker's speed.
The re-runs are checked against B's stored terminations (the same seeds give the same runs). With
``pedestrian_guard="arc_resume"`` (row gr) it also records, per step, whether the car was marked by an earlier hold
and whether the resume forced a pull-away (and whether the guard then held that forced action).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).parent))
from paired import outcome  # noqa: E402
from rerun import rerun_setup  # noqa: E402

from lerobot_parkformer.benchmark.runner import run_policy  # noqa: E402


def main() -> None:
    args, a, b, runs, lp = rerun_setup(lambda ra, rb: outcome(ra) == "success" and outcome(rb) == "timeout")
    policy = lp.policy
    log: list[dict] = []
    original = policy.guard
    original_resume = policy._guard_resume
    in_resume = [False]

    def logging_resume(batch, memory, action, held, generator):
        marked = policy._guard_marked
        marked = torch.zeros_like(held) if marked is None or marked.shape != held.shape else marked.clone()
        in_resume[0] = True
        out = original_resume(batch, memory, action, held, generator)
        in_resume[0] = False
        # The resume's own condition (modeling_parkformer.ParkformerPolicy._guard_resume), restated to log it.
        cfg = policy.config
        speed = policy._raw_state_entry(batch, 0, "log").abs()
        goal_far = torch.linalg.vector_norm(batch["observation.goal"][:, :2].float(), dim=-1) >= (
            cfg.pedestrian_guard_goal_radius_m
        )
        forced = marked & ~held & (speed < cfg.standstill_speed) & (action[:, 0] <= 0.0) & goal_far
        log[-1]["marked"] = marked.tolist()
        log[-1]["resumed"] = forced.tolist()
        log[-1]["out_pedal"] = out[:, 0].tolist()
        return out

    def logging_guard(batch, actions):
        guarded, held = original(batch, actions)
        if in_resume[0]:
            return guarded, held
        peds = batch["observation.pedestrians"][:, :, -1].float()
        present = peds[..., 6] > 0.5
        dist = torch.linalg.vector_norm(peds[..., :2], dim=-1).masked_fill(~present, float("inf"))
        near = dist.argmin(dim=1)
        vel = peds[torch.arange(len(near)), near, 2:4]
        log.append(
            {
                "held": held.tolist(),
                "net_pedal": actions[:, 0].tolist(),
                "speed": policy._raw_state_entry(batch, 0, "log").tolist(),
                "nearest_m": dist.min(dim=1).values.tolist(),
                "nearest_speed": torch.linalg.vector_norm(vel, dim=-1).tolist(),
            }
        )
        return guarded, held

    policy.guard = logging_guard
    policy._guard_resume = logging_resume
    records = run_policy(lp, runs, batch_size=len(runs))
    out = []
    for j, (run, rec) in enumerate(zip(runs, records, strict=True)):
        assert rec.termination == b[run.seed]["termination"], (run.seed, rec.termination)
        steps = [
            {k: v[j] for k, v in entry.items()} for entry in log[: rec.steps]
        ]  # the batch runs to the longest run; rows past their end are ignored
        last = steps[-150:]  # the last 15 s
        held = np.array([s["held"] for s in last])
        net_brake = np.array([s["net_pedal"] <= -1 + 1e-6 for s in last])
        marked = np.array([s.get("marked", False) for s in last])
        resumed = np.array([s.get("resumed", False) for s in last])
        out.append(
            {
                "seed": run.seed,
                "slot": run.target_slot,
                "pose": run.start_pose_index,
                "last15_guard_held": float(held.mean()),
                "last15_network_full_brake_unheld": float((net_brake & ~held).mean()),
                "last15_network_go_held": float((~net_brake & held).mean()),
                "run_guard_held_steps": int(sum(bool(s["held"]) for s in steps)),
                "run_resume_forced_steps": int(sum(bool(s.get("resumed", False)) for s in steps)),
                "run_last_hold_step": max((i for i, s in enumerate(steps) if s["held"]), default=-1),
                "run_steps": len(steps),
                "last15_marked": float(marked.mean()),
                "last15_resume_forced": float(resumed.mean()),
                "last15_network_full_brake_unheld_unmarked": float((net_brake & ~held & ~marked).mean()),
                "last15_nearest_m_median": float(np.median([s["nearest_m"] for s in last])),
                "last15_nearest_walker_speed_median": float(np.median([s["nearest_speed"] for s in last])),
            }
        )
        print(json.dumps(out[-1]))
    summary = {
        k: float(np.mean([o[k] for o in out]))
        for k in (
            "last15_guard_held",
            "last15_network_full_brake_unheld",
            "last15_network_go_held",
            "last15_marked",
            "last15_resume_forced",
            "last15_network_full_brake_unheld_unmarked",
        )
    }
    print("means over", len(out), "runs:", summary)
    Path(args.json).write_text(json.dumps({"runs": out, "means": summary}, indent=2))


if __name__ == "__main__":
    main()
