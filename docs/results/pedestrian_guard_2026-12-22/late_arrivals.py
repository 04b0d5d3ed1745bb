"""When do gu's near-slot timeouts reach the slot? (session 41, one-off diagnostic.)

python docs/results/pedestrian_guard_2026-12-22/late_arrivals.py CKPT SEED [SEED ...]
re-runs lot (perpendicular) runs with checkpoint CKPT and prints, per run, its termination, the first step within
0.3 m of the slot centre and the speed, goal distance, pedal and gear of every 4th of its last 40 steps.
"""

from __future__ import annotations

import sys

import torch

from lerobot_parkformer.benchmark.protocol import make_runs
from lerobot_parkformer.benchmark.runner import load_policy, run_policy


def main() -> None:
    torch.set_num_threads(1)
    ckpt, seeds = sys.argv[1], {int(s) for s in sys.argv[2:]}
    runs = [r for r in make_runs("perpendicular") if r.seed in seeds]
    lp = load_policy(ckpt, "perpendicular")
    policy = lp.policy
    log: list[
        tuple[list[float], list[float], list[float], list[float]]
    ] = []  # per step: speed, goal, pedal, gear
    original = policy.select_action

    def logging_select(batch, **kwargs):
        action = original(batch, **kwargs)
        speed = policy._raw_state_entry(batch, 0, "log")
        goal = torch.linalg.vector_norm(batch["observation.goal"][:, :2].float(), dim=-1)
        log.append((speed.tolist(), goal.tolist(), action[:, 0].tolist(), action[:, 2].tolist()))
        return action

    policy.select_action = logging_select
    records = run_policy(lp, runs, batch_size=len(runs))
    for j, (run, rec) in enumerate(zip(runs, records, strict=True)):
        print(run.seed, rec.termination, rec.steps)
        first_in = next((i for i, e in enumerate(log[: rec.steps]) if e[1][j] < 0.3), None)
        print("  first step within 0.3 m of the slot centre:", first_in)
        for i in range(max(0, rec.steps - 40), rec.steps, 4):
            speed, goal, pedal, gear = (x[j] for x in log[i])
            print(f"  step {i} speed {speed:+.2f} goal {goal:.2f} pedal {pedal:+.2f} reverse {gear:.0f}")


if __name__ == "__main__":
    main()
