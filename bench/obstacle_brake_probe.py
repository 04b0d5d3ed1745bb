"""Where would the obstacle brake stop the expert? The rule's false-alarm probe (session 46).

The scripted expert drives every ``--every``-th protocol run of a scenario alone (it parks them all without a
collision); on every step the obstacle brake of ``--checkpoint`` (its ``obstacle_brake_*`` settings, or those given
here) is applied to the expert's own control, and the probe counts the steps where it would replace a pedal above
full brake by a full brake, per run and by the car's speed. A rule that brakes the expert often would stop a
policy that drives like it short of its slot.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/obstacle_brake_probe.py \\
        lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --scenario parallel --every 8 --margin 0.1

With ``--slow V`` (session 52) the rule probed is the speed limit near obstacles instead (``obstacle_slow_speed``
V, ``--slow-lookahead`` and ``--slow-margin``): a step counts where it lowers the expert's pedal. With ``--apply``
the env is driven by the ruled control rather than the expert's own, so the terminations and steps say whether
the expert still parks, and how much slower, under the rule.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from dataclasses import replace
from pathlib import Path

import numpy as np


def probe(checkpoint: Path, scenario: str, every: int, overrides: dict, apply: bool = False) -> dict:
    """Counts of the steps where the rule brakes the expert (see the module docstring)."""
    import gymnasium as gym
    import torch

    import gym_parking  # noqa: F401
    from lerobot_parkformer.benchmark.protocol import make_runs
    from lerobot_parkformer.benchmark.runner import env_config_for
    from lerobot_parkformer.dagger import DaggerDriver
    from lerobot_parkformer.modeling_parkformer import saved_state_stats

    driver = DaggerDriver(checkpoint, expert_share=1.0)
    policy = driver.loaded.policy
    slow = overrides.get("obstacle_slow_speed", 0.0) > 0
    policy.config = replace(policy.config, obstacle_brake=not slow, **overrides)
    rule = policy._obstacle_slow if slow else policy._obstacle_brake
    if policy._state_stats is None:
        policy._state_stats = saved_state_stats(checkpoint)
    cfg = env_config_for(checkpoint, scenario)
    env = gym.make(cfg.gym_id, disable_env_checker=cfg.disable_env_checker, **cfg.gym_kwargs)
    per_run, speeds, steps = [], [], 0
    for run in make_runs(scenario)[::every]:
        driver.seed_episode(run.seed)
        obs, info = env.reset(seed=run.seed, options=run.reset_options())
        driver.reset(env)
        fired, done, n = 0, False, 0
        while not done:
            # The expert's label alone: the driver's own policy step (which DaggerDriver.act runs too) is not needed.
            label = driver.expert.act(obs)
            batch = driver._policy_batch(obs)
            with torch.inference_mode():
                braked = rule(batch, torch.as_tensor(label, dtype=torch.float32)[None])[0]
            if braked[0] < label[0] - 1e-6:
                fired += 1
                speeds.append(float(obs["agent_pos"][0]))
            control = braked.numpy().astype(label.dtype) if apply else label
            obs, _, terminated, truncated, info = env.step(control)
            n += 1
            done = terminated or truncated or n >= int(cfg.episode_length)
        steps += n
        per_run.append({"seed": run.seed, "slot": run.target_slot, "pose": run.start_pose_index, "steps": n,
                        "fired": fired, "termination": info.get("termination")})  # fmt: skip
    v = np.abs(np.array(speeds)) if speeds else np.zeros(0)
    return {
        "scenario": scenario,
        "settings": {
            k: getattr(policy.config, k)
            for k in (
                "obstacle_brake_margin_m",
                "obstacle_brake_reaction_s",
                "obstacle_brake_extra_m",
                "obstacle_brake_pedal_aware",
                "obstacle_slow_speed",
                "obstacle_slow_lookahead_m",
                "obstacle_slow_margin_m",
            )
        },  # fmt: skip
        "applied": apply,
        "runs": len(per_run),
        "steps": steps,
        "steps_braked": int(sum(r["fired"] for r in per_run)),
        "runs_braked": int(sum(r["fired"] > 0 for r in per_run)),
        "speed_when_braked_quartiles": np.percentile(v, [25, 50, 75]).tolist() if len(v) else None,
        "per_run": per_run,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path)
    p.add_argument("--scenario", choices=("perpendicular", "parallel"), default="parallel")
    p.add_argument("--every", type=int, default=8, help="probe every n-th protocol run")
    p.add_argument("--margin", type=float, help="obstacle_brake_margin_m (default: the checkpoint's)")
    p.add_argument("--reaction", type=float, help="obstacle_brake_reaction_s")
    p.add_argument("--extra", type=float, help="obstacle_brake_extra_m")
    p.add_argument("--pedal-aware", action="store_true", help="obstacle_brake_pedal_aware=True")
    p.add_argument(
        "--slow", type=float, help="probe obstacle_slow_speed at this limit, m/s, instead of the brake"
    )
    p.add_argument(
        "--slow-lookahead", type=float, default=2.0, help="obstacle_slow_lookahead_m (with --slow)"
    )
    p.add_argument("--slow-margin", type=float, default=0.3, help="obstacle_slow_margin_m (with --slow)")
    p.add_argument(
        "--apply", action="store_true", help="drive the env with the ruled control, not the expert's"
    )
    p.add_argument("--output", type=Path)
    args = p.parse_args()
    names = {
        "margin": "obstacle_brake_margin_m",
        "reaction": "obstacle_brake_reaction_s",
        "extra": "obstacle_brake_extra_m",
    }
    overrides = {names[k]: getattr(args, k) for k in names if getattr(args, k) is not None}
    if args.pedal_aware:
        overrides["obstacle_brake_pedal_aware"] = True
    if args.slow is not None:
        if overrides or args.pedal_aware:
            p.error("--slow probes the speed limit; the brake's options do not apply")
        overrides = {
            "obstacle_slow_speed": args.slow,
            "obstacle_slow_lookahead_m": args.slow_lookahead,
            "obstacle_slow_margin_m": args.slow_margin,
        }
    out = probe(args.checkpoint, args.scenario, args.every, overrides, args.apply)
    summary = {k: v for k, v in out.items() if k != "per_run"}
    print(json.dumps(summary, indent=2))
    print("expert terminations:", dict(Counter(r["termination"] for r in out["per_run"])))
    if args.output:
        args.output.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
