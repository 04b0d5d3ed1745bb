"""Print one protocol run step by step: the car's pose, speed, the policy's executed control and the expert's label.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/trace_run.py \\
        lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --scenario parallel --run 296 --every 5

``--run`` indexes ``make_runs(scenario)`` (order: slot, start pose, repetition; street slot 5 pose 5 repetition 0
is 296). The policy drives alone while the expert labels every step from the policy's own states: the loop of
``bench/labelled_rollouts.py``. Controls are [throttle/brake, steer, reverse].
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def trace(checkpoint: Path, scenario: str, index: int, every: int) -> None:
    """Drive run ``index`` and print every ``every``-th step, then the termination."""
    from labelled_rollouts import labelled_runs

    from lerobot_parkformer.benchmark.protocol import make_runs
    from lerobot_parkformer.benchmark.runner import env_config_for

    n_runs = len(make_runs(scenario))
    if not 0 <= index < n_runs:
        raise SystemExit(f"--run must be in 0..{n_runs - 1} for {scenario}, got {index}")
    fps = env_config_for(checkpoint, scenario).fps
    lr = next(labelled_runs(checkpoint, scenario, every=n_runs, offset=index))
    run = lr.run
    print(
        f"run {index}: slot {run.target_slot}, start pose {run.start_pose_index} {run.start_pose}, "
        f"repetition {run.repetition}, seed {run.seed}"
    )
    for step in range(0, len(lr.action), every):
        (x, y, yaw), action, label = lr.pose[step], lr.action[step], lr.label[step]
        print(
            f"t {step / fps:4.1f} s  pose ({x:6.2f}, {y:5.2f}, {np.degrees(yaw):6.1f} deg)  "
            f"v {lr.speed[step]:+5.2f}  policy [{action[0]:+.2f} {action[1]:+.2f} {action[2]:.0f}]  "
            f"expert [{label[0]:+.2f} {label[1]:+.2f} {label[2]:.0f}]"
        )
    print(f"end: {lr.termination} {lr.info.get('collided_with') or ''} after {len(lr.action)} steps")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path)
    p.add_argument("--scenario", choices=("perpendicular", "parallel"), default="parallel")
    p.add_argument("--run", type=int, required=True, help="index into the protocol's run list")
    p.add_argument("--every", type=int, default=5, help="print every n-th step (5 = 0.5 s)")
    args = p.parse_args()
    trace(args.checkpoint, args.scenario, args.run, args.every)


if __name__ == "__main__":
    main()
