"""Print one protocol run step by step: the car's pose, speed, the policy's executed control and the expert's label.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/trace_run.py \\
        lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --scenario parallel --run 296 --every 5

``--run`` indexes ``make_runs(scenario)`` (order: slot, start pose, repetition; street slot 5 pose 5 repetition 0
is 296). The policy drives alone (the DAgger driver at expert share 0); the expert labels every step from the
policy's own states, as ``bench/labelled_rollouts.py``. Controls are [throttle/brake, steer, reverse].
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

import gym_parking  # noqa: F401
from lerobot_parkformer.benchmark.protocol import make_runs
from lerobot_parkformer.benchmark.runner import env_config_for
from lerobot_parkformer.dagger import DaggerDriver


def trace(checkpoint: Path, scenario: str, index: int, every: int) -> None:
    """Drive run ``index`` and print every ``every``-th step, then the termination."""
    run = make_runs(scenario)[index]
    print(
        f"run {index}: slot {run.target_slot}, start pose {run.start_pose_index} {run.start_pose}, "
        f"repetition {run.repetition}, seed {run.seed}"
    )
    driver = DaggerDriver(checkpoint, expert_share=0.0)
    cfg = env_config_for(checkpoint, scenario)
    env = gym.make(cfg.gym_id, disable_env_checker=cfg.disable_env_checker, **cfg.gym_kwargs)
    driver.seed_episode(run.seed)
    obs, info = env.reset(seed=run.seed, options=run.reset_options())
    driver.reset(env)
    step, done = 0, False
    while not done:
        label = driver.act(obs)
        action = driver.executed_action()
        if step % every == 0:
            ego = env.unwrapped.ego
            print(
                f"t {step / 10:4.1f} s  pose ({ego.x:6.2f}, {ego.y:5.2f}, {np.degrees(ego.yaw):6.1f} deg)  "
                f"v {obs['agent_pos'][0]:+5.2f}  policy [{action[0]:+.2f} {action[1]:+.2f} {action[2]:.0f}]  "
                f"expert [{label[0]:+.2f} {label[1]:+.2f} {label[2]:.0f}]"
            )
        obs, _, terminated, truncated, info = env.step(action)
        step += 1
        done = terminated or truncated or step >= int(cfg.episode_length)
    print(f"end: {info.get('termination') or 'timeout'} {info.get('collided_with') or ''} after {step} steps")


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
