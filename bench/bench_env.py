"""Env speed: our parking world beside gym-pusht (LeRobot's pymunk env), measured in the same run on one core.

    .venv/bin/pip install -e ".[bench]"       # gym-pusht, for the reference
    .venv/bin/python bench/bench_env.py [--steps 2000] [--repeats 5]

Prints the median steps/s over ``--repeats`` runs for: parking with four 128x128 cameras, parking without cameras,
gym-pusht with its 96x96 camera, gym-pusht state-only, and the ratios. Targets (issue 2): >= 300 steps/s with the
cameras, >= 3,000 without. Actions are random (seeded); episodes reset when they end, and resets are counted in the
time (they are part of real use).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import cv2  # noqa: E402
import gymnasium as gym  # noqa: E402

import gym_parking  # noqa: E402, F401


def steps_per_second(make, steps: int, seed: int = 0) -> float:
    env = make()
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    dt = time.perf_counter() - t0
    env.close()
    return steps / dt


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    cv2.setNumThreads(1)

    cases = {
        "parking perpendicular, 4 cams 128x128": lambda: gym.make(
            "gym_parking/Perpendicular-v0", render_mode=None, image_size=128
        ),
        "parking parallel, 4 cams 128x128": lambda: gym.make(
            "gym_parking/Parallel-v0", render_mode=None, image_size=128
        ),
        "parking perpendicular, no cameras": lambda: gym.make(
            "gym_parking/Perpendicular-v0", render_mode=None, use_cameras=False
        ),
    }
    try:
        import gym_pusht  # noqa: F401

        cases["gym-pusht pixels 96x96"] = lambda: gym.make(
            "gym_pusht/PushT-v0", obs_type="pixels_agent_pos", observation_width=96, observation_height=96
        )
        cases["gym-pusht state only"] = lambda: gym.make("gym_pusht/PushT-v0", obs_type="state")
    except ImportError:
        print("gym-pusht is not installed (pip install -e '.[bench]'): reference rows skipped.")

    results: dict[str, list[float]] = {name: [] for name in cases}
    for r in range(args.repeats):
        # Interleave the cases so that machine noise hits all of them alike.
        for name, make in cases.items():
            results[name].append(steps_per_second(make, args.steps, seed=r))
    med = {name: statistics.median(v) for name, v in results.items()}
    print(f"{'case':45s} {'median steps/s':>15s}   runs")
    for name, v in results.items():
        print(f"{name:45s} {med[name]:15.0f}   {', '.join(f'{x:.0f}' for x in v)}")
    if "gym-pusht pixels 96x96" in med:
        ratio_cam = med["parking perpendicular, 4 cams 128x128"] / med["gym-pusht pixels 96x96"]
        ratio_state = med["parking perpendicular, no cameras"] / med["gym-pusht state only"]
        print(f"ratio parking 4 cams / pusht 1 cam: {ratio_cam:.2f}")
        print(f"ratio parking state / pusht state:  {ratio_state:.2f}")


if __name__ == "__main__":
    main()
