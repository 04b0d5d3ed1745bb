"""Protocol runs driven by a policy alone while the expert labels every step: the loop the closed-loop probes share.

``bench/yield_probe.py closed-loop`` and ``bench/stall_probe.py`` both drive the benchmark's runs with the DAgger
driver at expert share 0 (the policy's action is executed, the expert's label is recorded) and then read different
things from each run.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np


@dataclass
class LabelledRun:
    """One protocol run: per step (T of them) the ego speed, the expert's label, the executed policy action and
    whether the expert's pedestrian guard said hold on that step; plus the final ``info`` and its termination."""

    run: Any
    termination: str
    info: dict[str, Any]
    speed: np.ndarray
    """(T,) m/s, the observation the step acted on."""
    label: np.ndarray
    """(T, 3) the expert's control."""
    action: np.ndarray
    """(T, 3) the policy's control (executed)."""
    guard: np.ndarray
    """(T,) bool, the expert's pedestrian guard held on this step."""
    pose: np.ndarray
    """(T, 3) the ego centre's world pose (x m, y m, yaw rad) the step acted on."""
    walker_distance: np.ndarray
    """(T,) distance (m) from the ego centre to the nearest present pedestrian in the observation the step acted on
    (inf when none is present)."""
    go_prob: np.ndarray | None = None
    """(T,) the policy's probability of a throttle as its next pedal, on standing steps (NaN elsewhere); only with
    ``go_prob=True``."""
    go_prob_variants: np.ndarray | None = None
    """(T, V) the same probability with the observation changed by each of ``variants`` (NaN where not standing);
    only with ``variants``."""


def add_run_arguments(parser: argparse.ArgumentParser, scenario: str = "perpendicular") -> None:
    """The protocol-run selection every closed-loop probe takes, as ``labelled_runs`` reads it: ``--scenario``,
    ``--quick``, ``--every`` and ``--offset``."""
    parser.add_argument("--scenario", choices=("perpendicular", "parallel"), default=scenario)
    parser.add_argument("--quick", action="store_true", help="the quick protocol's runs")
    parser.add_argument("--every", type=int, default=1, help="every n-th protocol run")
    parser.add_argument(
        "--offset", type=int, default=0, help="first protocol run (with --every: a share of the runs)"
    )


def labelled_runs(
    checkpoint: Path,
    scenario: str,
    quick: bool = False,
    every: int = 1,
    offset: int = 0,
    go_prob: bool = False,
    standing_speed: float | None = None,
    variants: dict[str, Callable[[dict[str, Any]], dict[str, Any]]] | None = None,
) -> Iterator[LabelledRun]:
    """Drive every ``every``-th protocol run of ``scenario`` from ``offset`` with ``checkpoint``, expert labelling.

    ``go_prob``: also read the policy's probability of pulling away on every step where |speed| < ``standing_speed``
    (one extra forward pass on those steps; the executed actions are unchanged); default: the vehicle's
    ``standstill_speed``. ``variants``: name -> a function returning a changed copy of an env observation; on the
    same standing steps the pull-away probability is also read for each changed observation (counterfactual
    inputs: what keeps the brake on)."""
    import gymnasium as gym

    import gym_parking  # noqa: F401
    from gym_parking.pedestrians import nearest_pedestrian_distance
    from gym_parking.vehicle import VehicleParams
    from lerobot_parkformer.benchmark.protocol import make_runs
    from lerobot_parkformer.benchmark.runner import env_config_for
    from lerobot_parkformer.dagger import DaggerDriver

    if standing_speed is None:
        standing_speed = VehicleParams().standstill_speed
    runs = make_runs(scenario, quick=quick)[offset::every]
    driver = DaggerDriver(checkpoint, expert_share=0.0)
    cfg = env_config_for(checkpoint, scenario)
    env = gym.make(cfg.gym_id, disable_env_checker=cfg.disable_env_checker, **cfg.gym_kwargs)
    max_steps = int(cfg.episode_length)
    for run in runs:
        driver.seed_episode(run.seed)
        obs, info = env.reset(seed=run.seed, options=run.reset_options())
        driver.reset(env)
        speed, label, action, guard, pose, walker, probs, vprobs = [], [], [], [], [], [], [], []
        done = False
        while not done:
            holds = driver.expert.holds
            speed.append(float(obs["agent_pos"][0]))
            ego = env.unwrapped.ego
            pose.append((ego.x, ego.y, ego.yaw))
            walker.append(float(nearest_pedestrian_distance(obs["pedestrians"])))
            standing = abs(speed[-1]) < standing_speed
            if go_prob:
                probs.append(driver.policy_go_probability(obs) if standing else float("nan"))
            if variants:
                vprobs.append(
                    [
                        driver.policy_go_probability(f(obs)) if standing else float("nan")
                        for f in variants.values()
                    ]
                )
            label.append(driver.act(obs))  # the expert's label; the policy's action is executed
            guard.append(driver.expert.holds > holds)
            action.append(driver.executed_action())
            obs, _, terminated, truncated, info = env.step(action[-1])
            done = terminated or truncated or len(action) >= max_steps
        yield LabelledRun(
            run=run,
            termination=info.get("termination") or "timeout",
            info=info,
            speed=np.array(speed),
            label=np.array(label),
            action=np.array(action),
            guard=np.array(guard, dtype=bool),
            pose=np.array(pose, dtype=np.float64),
            walker_distance=np.array(walker, dtype=np.float64),
            go_prob=np.array(probs) if go_prob else None,
            go_prob_variants=np.array(vprobs, dtype=np.float64).reshape(len(action), -1)
            if variants
            else None,
        )
