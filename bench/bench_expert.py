"""Expert speed: its per-step ``act`` time and its planning time, beside the world's own step in the same run.

    .venv/bin/python bench/bench_expert.py [--episodes 8] [--repeats 3]

For each scenario and each repeat, drives ``--episodes`` expert episodes (pedestrians on, snapped controls, no
cameras: the recorder's BEV-free path) and records the mean ``act`` time per step and the mean planning time per
episode (first plan, clearance map and re-plans). The reference is the world's own ``env.step`` without cameras,
timed on the same steps, so the ratio says how much the expert adds to a recording step whatever the machine's
speed. Prints medians over the repeats. The expert must act well inside the world's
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

from gym_parking import GYM_IDS  # noqa: E402  (importing the package registers the ids)
from gym_parking.expert import ParkingExpert  # noqa: E402


def expert_run(scenario: str, episodes: int, seed: int) -> tuple[float, float, float]:
    """Drive ``episodes`` expert episodes; returns (expert ``act`` ms per step, world ``env.step`` ms per step,
    planning ms per episode). The world's step is timed on the same steps, so both share the machine's state."""
    env = gym.make(GYM_IDS[scenario], use_cameras=False, render_mode=None)
    expert = ParkingExpert(snap=True)
    act_s, world_s, steps, plan_s = 0.0, 0.0, 0, 0.0
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        expert.reset(env)
        while True:
            a = expert.act(obs)
            t0 = time.perf_counter()
            obs, _, terminated, truncated, _ = env.step(a)
            world_s += time.perf_counter() - t0
            if terminated or truncated:
                break
        act_s += expert.act_time
        steps += expert.steps
        plan_s += expert.plan_time
    env.close()
    n = max(1, steps)
    return 1e3 * act_s / n, 1e3 * world_s / n, 1e3 * plan_s / episodes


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
            a_ms, w_ms, p_ms = expert_run(scenario, args.episodes, args.seed)
            act.append(a_ms)
            world.append(w_ms)
            plan.append(p_ms)
        a, w, pl = statistics.median(act), statistics.median(world), statistics.median(plan)
        print(f"{scenario:<14} {a:>19.3f} {w:>14.3f} {a / w:>6.2f} {pl:>16.1f}")


if __name__ == "__main__":
    main()
