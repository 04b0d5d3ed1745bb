"""Speed of a decoding option: a checkpoint's ``select_action`` as it is and with config fields set, same run.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/bench_mirror.py \\
        lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --batch-sizes 1 16 --iters 40
    ... --set decoding='"steer_mean"'                          # any config fields (JSON values)
    ... --set ensemble_paths='["/tmp/pf_smcgohl"]'            # a deep ensemble's members (session 51)

Both policies are the same checkpoint loaded twice (the fields, by default ``mirror_ensemble=true``, set on the
second), fed the same batch of real lot observations (the protocol's first runs, reset), with the calls interleaved
so that load from other processes hits both alike. Prints the median latency (ms) of each and their ratio per batch
size.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path)
    p.add_argument("--batch-sizes", type=int, nargs="+", default=[1, 16])
    p.add_argument("--iters", type=int, default=40)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument(
        "--set",
        nargs="+",
        default=["mirror_ensemble=true"],
        metavar="FIELD=JSON",
        help="config fields of the second policy (default: mirror_ensemble=true)",
    )
    args = p.parse_args()
    fields = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep:
            p.error(f"--set takes FIELD=JSON, got {item!r}")
        fields[key] = json.loads(value)

    import gymnasium as gym
    import torch
    from lerobot.envs import preprocess_observation

    import gym_parking  # noqa: F401
    from lerobot_parkformer.benchmark.protocol import make_runs
    from lerobot_parkformer.benchmark.runner import _stack_obs, load_policy
    from lerobot_parkformer.modeling_parkformer import saved_state_stats

    torch.set_num_threads(args.threads)
    plain = load_policy(args.checkpoint, "perpendicular", device="cpu")
    other = load_policy(args.checkpoint, "perpendicular", device="cpu")
    for key, value in fields.items():
        if not hasattr(other.policy.config, key):
            p.error(f"ParkformerConfig has no field {key!r}")
        setattr(other.policy.config, key, value)
    if "ensemble_paths" in fields:  # members are loaded when a policy is built: load them for the new list
        other.policy._members = other.policy._load_members()
    other.policy._state_stats = saved_state_stats(args.checkpoint)  # for the options that read raw speeds
    label = ", ".join(args.set)
    env = gym.make(plain.env_cfg.gym_id, disable_env_checker=True, **plain.env_cfg.gym_kwargs)
    runs = make_runs("perpendicular")
    obs = [env.reset(seed=r.seed, options=r.reset_options())[0] for r in runs[: max(args.batch_sizes)]]
    task = env.unwrapped.task_description
    for n in args.batch_sizes:
        observation = preprocess_observation(_stack_obs(obs[:n]))
        observation["task"] = [task] * n
        batch = plain.preprocessor(plain.env_preprocessor(observation))
        times: dict[str, list[float]] = {"plain": [], label: []}
        for i in range(args.iters + 3):
            for name, lp in (("plain", plain), (label, other)):
                lp.policy.reset()
                t = time.perf_counter()
                with torch.inference_mode():
                    lp.policy.select_action(batch)
                if i >= 3:  # warm-up calls are not counted
                    times[name].append((time.perf_counter() - t) * 1e3)
        a, b = (statistics.median(times[k]) for k in ("plain", label))
        print(
            f"batch {n:3d}: plain {a:7.1f} ms, {label} {b:7.1f} ms (median of {args.iters}), ratio {b / a:.2f}"
        )


if __name__ == "__main__":
    main()
