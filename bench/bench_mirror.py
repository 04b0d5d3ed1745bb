"""Speed of the mirror ensemble: a checkpoint's ``select_action`` with and without ``mirror_ensemble``, same run.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/bench_mirror.py \\
        lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --batch-sizes 1 16 --iters 40

Both policies are the same checkpoint loaded twice (the ensemble set on the second), fed the same batch of real
lot observations (the protocol's first runs, reset), with the calls interleaved so that load from other processes
hits both alike. Prints the median latency (ms) of each and their ratio per batch size.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path)
    p.add_argument("--batch-sizes", type=int, nargs="+", default=[1, 16])
    p.add_argument("--iters", type=int, default=40)
    p.add_argument("--threads", type=int, default=1)
    args = p.parse_args()

    import gymnasium as gym
    import torch
    from lerobot.envs import preprocess_observation

    import gym_parking  # noqa: F401
    from lerobot_parkformer.benchmark.protocol import make_runs
    from lerobot_parkformer.benchmark.runner import _stack_obs, load_policy
    from lerobot_parkformer.modeling_parkformer import saved_state_stats

    torch.set_num_threads(args.threads)
    plain = load_policy(args.checkpoint, "perpendicular", device="cpu")
    ensemble = load_policy(args.checkpoint, "perpendicular", device="cpu")
    ensemble.policy.config.mirror_ensemble = True
    ensemble.policy._state_stats = saved_state_stats(args.checkpoint)
    env = gym.make(plain.env_cfg.gym_id, disable_env_checker=True, **plain.env_cfg.gym_kwargs)
    runs = make_runs("perpendicular")
    obs = [env.reset(seed=r.seed, options=r.reset_options())[0] for r in runs[: max(args.batch_sizes)]]
    task = env.unwrapped.task_description
    for n in args.batch_sizes:
        observation = preprocess_observation(_stack_obs(obs[:n]))
        observation["task"] = [task] * n
        batch = plain.preprocessor(plain.env_preprocessor(observation))
        times: dict[str, list[float]] = {"plain": [], "mirror_ensemble": []}
        for i in range(args.iters + 3):
            for name, lp in (("plain", plain), ("mirror_ensemble", ensemble)):
                lp.policy.reset()
                t = time.perf_counter()
                with torch.inference_mode():
                    lp.policy.select_action(batch)
                if i >= 3:  # warm-up calls are not counted
                    times[name].append((time.perf_counter() - t) * 1e3)
        a, b = (statistics.median(times[k]) for k in ("plain", "mirror_ensemble"))
        print(
            f"batch {n:3d}: plain {a:7.1f} ms, mirror_ensemble {b:7.1f} ms (median of {args.iters}), ratio {b / a:.2f}"
        )


if __name__ == "__main__":
    main()
