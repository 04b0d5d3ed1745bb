"""Expert speed: its per-step ``act`` time and its planning time, beside the world's own step in the same run.

    .venv/bin/python bench/bench_expert.py [--episodes 8] [--repeats 3]

For each scenario and each repeat, drives ``--episodes`` expert episodes (pedestrians on, snapped controls, no
cameras: the recorder's BEV-free path) and records the mean ``act`` time per step and the mean planning time per
episode (first plan, clearance map and re-plans). The reference is the world's ``env.step`` without cameras on the
same episodes' action streams, replayed in the same run, so the ratio says how much the expert adds to a recording
step whatever the machine's speed. Prints medians over the repeats. The expert must act well inside the world's
0.1 s control period; its measured figures are in docs/expert.md.

Timing is kept out of the unit tests (the machines are noisy); this is where it is measured.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import gym_parking  # noqa: E402, F401  (registers the ids)
from gym_parking.expert import ParkingExpert  # noqa: E402

GYM_IDS = {"perpendicular": "gym_parking/Perpendicular-v0", "parallel": "gym_parking/Parallel-v0"}


def expert_run(scenario: str, episodes: int, seed: int) -> tuple[float, float, list[list[np.ndarray]]]:
    """Drive ``episodes`` expert episodes; returns (act ms per step, plan ms per episode, action streams)."""
    env = gym.make(GYM_IDS[scenario], use_cameras=False, render_mode=None)
    expert = ParkingExpert(snap=True)
    act_s, steps, plan_s, streams = 0.0, 0, 0.0, []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        expert.reset(env)
        actions = []
        while True:
            a = expert.act(obs)
            actions.append(a)
            obs, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                break
        act_s += expert.act_time
        steps += expert.steps
        plan_s += expert.plan_time
        streams.append(actions)
    env.close()
    return 1e3 * act_s / max(1, steps), 1e3 * plan_s / episodes, streams


def world_step_ms(scenario: str, seed: int, streams: list[list[np.ndarray]]) -> float:
    """Mean ``env.step`` time (ms) replaying the recorded action streams on the same seeds (no expert)."""
    env = gym.make(GYM_IDS[scenario], use_cameras=False, render_mode=None)
    total, n = 0.0, 0
    for k, actions in enumerate(streams):
        env.reset(seed=seed + k)
        t0 = time.perf_counter()
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            n += 1
            if terminated or truncated:
                break
        total += time.perf_counter() - t0
    env.close()
    return 1e3 * total / max(1, n)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--episodes", type=int, default=8, help="expert episodes per scenario and repeat (default 8)"
    )
    p.add_argument("--repeats", type=int, default=3, help="repeats; medians are printed (default 3)")
    p.add_argument("--seed", type=int, default=0, help="first episode seed (default 0)")
    args = p.parse_args(argv)
    if args.episodes < 1 or args.repeats < 1:
        p.error("--episodes and --repeats must be at least 1")
    print(
        f"{'scenario':<14} {'expert act ms/step':>19} {'world step ms':>14} {'ratio':>6} {'plan ms/episode':>16}"
    )
    for scenario in GYM_IDS:
        act, world, plan = [], [], []
        for _ in range(args.repeats):
            a_ms, p_ms, streams = expert_run(scenario, args.episodes, args.seed)
            act.append(a_ms)
            plan.append(p_ms)
            world.append(world_step_ms(scenario, args.seed, streams))
        a, w, pl = statistics.median(act), statistics.median(world), statistics.median(plan)
        print(f"{scenario:<14} {a:>19.3f} {w:>14.3f} {a / w:>6.2f} {pl:>16.1f}")


if __name__ == "__main__":
    main()
