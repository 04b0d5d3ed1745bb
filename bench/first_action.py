"""Does a ParkFormer checkpoint start the protocol's runs the way the expert does? The first-action probe.

For every start (slot x start pose, the first repetition) of a scenario's protocol, the env is reset from the run's
seed and options, the expert plans from that state and gives its first control (the DAgger driver's expert, snapped
to the action bins: the label the datasets record), and the policy (greedy, one decoded step) gives its own on the
same observation. A start *agrees* when the two ask for the same gear and
steers within ``--agree`` of each other (the pedal is not compared: the first pedal is a pull-away in both).
Unlike ``bench/start_probe.py`` (recorded street episodes, grouped by the lane-end planter), this reads the
held-out protocol's own starts, so a disagreement can be set beside the run's closed-loop outcome in the
benchmark's ``table.json``.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/first_action.py lerobot_parkformer/pretrained/parkformer_bev_dagger6_cpu \\
        --scenario parallel

Prints the starts per slot and writes JSON with ``--output``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

AGREE = 0.3
"""Steer distance (of the [-1, 1] range) within which two first steers agree."""


def first_actions_agree(expert: np.ndarray, policy: np.ndarray, agree: float = AGREE) -> bool:
    """Whether two controls (throttle/brake, steer, reverse) ask for the same gear and steer within ``agree``."""
    expert = np.asarray(expert, dtype=np.float64).reshape(-1)
    policy = np.asarray(policy, dtype=np.float64).reshape(-1)
    if expert.shape != (3,) or policy.shape != (3,):
        raise ValueError(f"expected two controls of shape (3,), got {expert.shape} and {policy.shape}")
    same_gear = (expert[2] > 0.5) == (policy[2] > 0.5)
    return bool(same_gear and abs(expert[1] - policy[1]) < agree)


def first_action_probe(args: argparse.Namespace) -> dict[str, Any]:
    import gymnasium as gym

    import gym_parking  # noqa: F401
    from lerobot_parkformer.benchmark.protocol import make_runs
    from lerobot_parkformer.benchmark.runner import env_config_for
    from lerobot_parkformer.dagger import DaggerDriver

    t0 = time.perf_counter()
    runs = [r for r in make_runs(args.scenario) if r.repetition == 0]
    # The DAgger driver holds both: the expert as it labels the datasets and the policy behind lerobot-eval's
    # processors (the loop of bench/labelled_rollouts.py).
    driver = DaggerDriver(args.checkpoint, expert_share=0.0)
    cfg = env_config_for(args.checkpoint, args.scenario)
    env = gym.make(cfg.gym_id, disable_env_checker=cfg.disable_env_checker, **cfg.gym_kwargs)
    starts = []
    try:
        for run in runs:
            obs, _ = env.reset(seed=run.seed, options=run.reset_options())
            driver.reset(env)
            e_act = np.asarray(driver.expert.act(obs), dtype=np.float64)
            p_act = driver.policy_action(obs).astype(np.float64)
            target = env.unwrapped.scene.target
            starts.append(
                {
                    "target_slot": run.target_slot,
                    "start_pose_index": run.start_pose_index,
                    "seed": run.seed,
                    "offset_along_m": round(float(run.start_pose[0] - target.x), 2),
                    "expert": [round(float(v), 3) for v in e_act],
                    "policy": [round(float(v), 3) for v in p_act],
                    "agree": first_actions_agree(e_act, p_act, args.agree),
                }
            )
    finally:
        env.close()
    per_slot: dict[int, list[int]] = {}
    for s in starts:
        agg = per_slot.setdefault(s["target_slot"], [0, 0])
        agg[0] += int(s["agree"])
        agg[1] += 1
    for slot, (a, n) in sorted(per_slot.items()):
        bad = [s["start_pose_index"] for s in starts if s["target_slot"] == slot and not s["agree"]]
        print(
            f"{args.scenario} slot {slot}: first action agrees with the expert on {a} of {n} starts; not on poses {bad}"
        )
    return {
        "checkpoint": str(args.checkpoint),
        "scenario": args.scenario,
        "agree_tolerance": args.agree,
        "agree": sum(int(s["agree"]) for s in starts),
        "starts": len(starts),
        "per_slot": {str(k): v for k, v in sorted(per_slot.items())},
        "wall_s": round(time.perf_counter() - t0, 1),
        "runs": starts,
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path)
    p.add_argument("--scenario", choices=("perpendicular", "parallel"), default="parallel")
    p.add_argument("--agree", type=float, default=AGREE)
    p.add_argument("--output", type=Path, help="write the result as JSON here")
    args = p.parse_args(argv)
    result = first_action_probe(args)
    if args.output:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
