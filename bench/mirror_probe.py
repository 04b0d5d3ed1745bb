"""Is the network's steering mirror-symmetric? Drive protocol runs and read each step's steer for the observation
and for its mirror image.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/mirror_probe.py \\
        lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --scenario perpendicular --every 8

The lot is mirror-symmetric about any slot's axis, and so are the car's kinematics: an observation seen in a
mirror (the ego's left and right swapped, :func:`lerobot_parkformer.mirror.mirror_batch`) is another observation
of the same world, and the right steer for it is the negated steer. A network without a handedness gives
``steer(mirror(x)) = -steer(x)``. Its handedness on a step is ``(steer(x) + steer(mirror(x))) / 2`` (fraction of full lock; 0 for a symmetric
network). The probe reads it from the expected steer of the first step's steer token (softmax over the steer bins,
after the arg-max pedal, as greedy decoding takes it) and from the arg-max bin, on every step and on the steps of
the final reverse (within ``--near-m`` of the slot centre, in reverse gear), and prints the runs' signed final
heading error (car yaw minus slot yaw, nearest slot direction, deg). The policy drives as in the benchmark
(greedy); the mirrored pass changes nothing it does.

The street is not mirror-symmetric (its kerb is on one side), so there the mirror image is a world the network has
not seen: read its figures as a description only.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np


def signed_heading_error_deg(yaw: float, slot_yaw: float) -> float:
    """Car yaw minus slot yaw, taken against the nearer slot direction (either heading), degrees."""
    e = (yaw - slot_yaw + math.pi) % (2 * math.pi) - math.pi
    if abs(e) > math.pi / 2:
        e = (e + 2 * math.pi) % (2 * math.pi) - math.pi
    return math.degrees(e)


def steer_readings(policy: Any, batch: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """Expected steer (softmax over the steer bins) and arg-max steer of the first step, per batch row (B,) each,
    with the first pedal token at its arg-max (as greedy decoding takes it)."""
    import torch

    model = policy.model
    tok = model.tokenizer
    with torch.inference_mode():
        memory, _ = policy.encode(batch)
        b = memory.shape[0]
        bos = torch.full((b, 1), tok.bos_id, dtype=torch.long)
        logits = model.decoder(bos, memory)[:, 0].masked_fill(~tok.allowed[0], float("-inf"))
        pedal = logits.argmax(dim=-1, keepdim=True)
        logits = model.decoder(torch.cat([bos, pedal], dim=1), memory)[:, 1]
        lo, hi = tok.id_range(1)
        probs = torch.softmax(logits[:, lo:hi], dim=-1)
        values = tok.axis_values(1)
        return (probs @ values).numpy(), values[probs.argmax(dim=-1)].numpy()


def probe(checkpoint: Path, scenario: str, every: int, offset: int, near_m: float) -> dict[str, Any]:
    """Drive every ``every``-th protocol run from ``offset``; return the handedness summary and per-run rows."""
    import gymnasium as gym
    import torch
    from lerobot.envs import preprocess_observation
    from lerobot.utils.constants import ACTION

    import gym_parking  # noqa: F401
    from lerobot_parkformer.benchmark.protocol import make_runs
    from lerobot_parkformer.benchmark.runner import _stack_obs, load_policy
    from lerobot_parkformer.mirror import mirror_batch, paired_batch
    from lerobot_parkformer.modeling_parkformer import saved_state_stats

    torch.set_num_threads(1)
    lp = load_policy(checkpoint, scenario, device="cpu")
    env = gym.make(
        lp.env_cfg.gym_id, disable_env_checker=lp.env_cfg.disable_env_checker, **lp.env_cfg.gym_kwargs
    )
    max_steps = int(lp.env_cfg.episode_length)
    task = env.unwrapped.task_description
    state_stats = saved_state_stats(Path(checkpoint))

    def batch_of(observations: list[dict[str, Any]]) -> dict[str, Any]:
        observation = preprocess_observation(_stack_obs(observations))
        observation["task"] = [task] * len(observations)
        return lp.preprocessor(lp.env_preprocessor(observation))

    all_bias, all_bias_max, near_bias, near_bias_max, runs_out = [], [], [], [], []
    for run in make_runs(scenario)[offset::every]:
        obs, info = env.reset(seed=run.seed, options=run.reset_options())
        lp.policy.reset()
        steps = 0
        while steps < max_steps:
            steps += 1
            u = env.unwrapped
            batch = batch_of([obs])
            expected, argmax = steer_readings(
                lp.policy, paired_batch(batch, mirror_batch(batch, *state_stats))
            )
            bias, bias_max = float(expected.sum() / 2), float(argmax.sum() / 2)
            all_bias.append(bias)
            all_bias_max.append(bias_max)
            slot = u.scene.target
            if math.hypot(u.ego.x - slot.x, u.ego.y - slot.y) < near_m and obs["agent_pos"][3] > 0.5:
                near_bias.append(bias)
                near_bias_max.append(bias_max)
            with torch.inference_mode():
                action = lp.policy.select_action(batch)
            action = lp.env_postprocessor({ACTION: lp.postprocessor(action)})[ACTION].numpy()[0]
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        u = env.unwrapped
        runs_out.append(
            {
                "seed": run.seed,
                "slot": run.target_slot,
                "start_pose": run.start_pose_index,
                "termination": info.get("termination") or "timeout",
                "steps": steps,
                "heading_error_deg": signed_heading_error_deg(u.ego.yaw, u.scene.target.yaw),
            }
        )
        r = runs_out[-1]
        print(
            f"run seed {r['seed']}: {r['termination']:9s} signed heading error {r['heading_error_deg']:+.2f} deg"
        )

    def stats(x: list[float]) -> dict[str, float]:
        a = np.asarray(x, dtype=np.float64)
        if a.size == 0:
            return {"n": 0}
        return {
            "n": int(a.size),
            "mean": float(a.mean()),
            "median": float(np.median(a)),
            "se": float(a.std(ddof=1) / math.sqrt(a.size)) if a.size > 1 else float("nan"),
            "share_negative": float((a < 0).mean()),
        }

    success = [r["heading_error_deg"] for r in runs_out if r["termination"] == "success"]
    return {
        "checkpoint": str(checkpoint),
        "scenario": scenario,
        "every": every,
        "offset": offset,
        "near_m": near_m,
        "handedness_expected_steer_all_steps": stats(all_bias),
        "handedness_argmax_steer_all_steps": stats(all_bias_max),
        "handedness_expected_steer_final_reverse": stats(near_bias),
        "handedness_argmax_steer_final_reverse": stats(near_bias_max),
        "signed_heading_error_deg_successes": stats(success),
        "runs": runs_out,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path)
    p.add_argument("--scenario", choices=("perpendicular", "parallel"), default="perpendicular")
    p.add_argument("--every", type=int, default=8, help="every n-th protocol run")
    p.add_argument("--offset", type=int, default=0, help="first protocol run")
    p.add_argument("--near-m", type=float, default=1.5, help="final-reverse radius around the slot centre, m")
    p.add_argument("--output", type=Path, help="write the summary as JSON here")
    args = p.parse_args()
    out = probe(args.checkpoint, args.scenario, args.every, args.offset, args.near_m)
    summary = {k: v for k, v in out.items() if k != "runs"}
    print(json.dumps(summary, indent=2))
    if args.output:
        args.output.write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
