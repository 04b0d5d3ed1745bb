"""Speed benchmark: ParkFormer beside LeRobot 0.6.1's ACT on the same inputs, in the same run.

Inputs: four 128 x 128 cameras + a 4-d state (+ goal and pedestrians for ParkFormer, which ACT ignores), random
values; action (3,). ACT is LeRobot's default configuration with its ResNet18 trained from scratch (no weight
download), chunk 100. Both run on ``--threads`` CPU threads (default 2).

Measured:
- ``select_action`` latency at batch 1 (p50 / p90), with ``reset()`` before every call so that each call runs the
  network (ACT would otherwise pop from its 100-step queue);
- a training step (forward, backward, AdamW step) at ``--batch-size``, as samples/s;
  ParkFormer and ACT iterations are interleaved so that load from other processes hits both alike;
- parameter counts, and the peak resident memory (VmHWM, reset after the imports) of a child process that builds
  one policy and runs both loops (inference: model + 3 select_action calls; train: + 2 training steps at
  ``--batch-size``); the RSS after the imports (torch + lerobot, the same for both) is printed beside it.

Usage::

    .venv/bin/python bench/bench_policy.py                       # camera path, default (CPU) config
    .venv/bin/python bench/bench_policy.py --perception bev_gt   # ground-truth BEV path
    .venv/bin/python bench/bench_policy.py --config configs/parkformer_paper.json --no-act
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import statistics
import time
from pathlib import Path
from typing import Any

import torch

CAMERAS = ("front", "rear", "left", "right")


def _features(image: int, bev: int) -> tuple[dict, dict]:
    from lerobot.configs.types import FeatureType, PolicyFeature

    from gym_parking.features import (
        CAMERA_KEYS,
        MAX_PEDESTRIANS,
        OBS_BEV,
        OBS_GOAL,
        OBS_PEDESTRIANS,
        OBS_STATE,
        PED_FEATURES,
        PED_HISTORY,
    )

    inputs = {k: PolicyFeature(FeatureType.VISUAL, (3, image, image)) for k in CAMERA_KEYS}
    inputs[OBS_STATE] = PolicyFeature(FeatureType.STATE, (4,))
    inputs[OBS_GOAL] = PolicyFeature(FeatureType.STATE, (3,))
    inputs[OBS_PEDESTRIANS] = PolicyFeature(FeatureType.STATE, (MAX_PEDESTRIANS, PED_HISTORY, PED_FEATURES))
    inputs[OBS_BEV] = PolicyFeature(FeatureType.STATE, (5, bev, bev))
    outputs = {"action": PolicyFeature(FeatureType.ACTION, (3,))}
    return inputs, outputs


def make_parkformer(args: argparse.Namespace) -> torch.nn.Module:
    from lerobot_parkformer import ParkformerConfig, ParkformerPolicy

    inputs, outputs = _features(args.image_size, args.bev_size)
    overrides: dict[str, Any] = {}
    if args.config:
        data = json.loads(Path(args.config).read_text())
        overrides = {k: v for k, v in data.get("policy", data).items() if k not in ("type", "device")}
        overrides = {k: v for k, v in overrides.items() if k in ParkformerConfig.__dataclass_fields__}
        overrides.pop("push_to_hub", None)
    if args.perception:
        overrides["perception"] = args.perception
    cfg = ParkformerConfig(device="cpu", input_features=inputs, output_features=outputs, **overrides)
    return ParkformerPolicy(cfg)


def make_act(args: argparse.Namespace) -> torch.nn.Module:
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy

    from gym_parking.features import CAMERA_KEYS, OBS_STATE

    inputs, outputs = _features(args.image_size, args.bev_size)
    inputs = {k: v for k, v in inputs.items() if k in (*CAMERA_KEYS, OBS_STATE)}
    cfg = ACTConfig(
        device="cpu", input_features=inputs, output_features=outputs, pretrained_backbone_weights=None
    )
    return ACTPolicy(cfg)


def make_batch(b: int, args: argparse.Namespace, chunk: int) -> dict[str, torch.Tensor]:
    from gym_parking.features import (
        CAMERA_KEYS,
        OBS_BEV,
        OBS_GOAL,
        OBS_PEDESTRIANS,
        OBS_PEDESTRIANS_FUTURE,
        OBS_STATE,
    )

    g = torch.Generator().manual_seed(0)
    batch = {k: torch.rand(b, 3, args.image_size, args.image_size, generator=g) for k in CAMERA_KEYS}
    batch[OBS_STATE] = torch.randn(b, 4, generator=g)
    batch[OBS_GOAL] = torch.randn(b, 3, generator=g) * torch.tensor([5.0, 5.0, 1.0])
    ped = torch.randn(b, 4, 10, 7, generator=g)
    ped[..., 6] = 1.0
    batch[OBS_PEDESTRIANS] = ped
    fut = torch.randn(b, 4, 10, 3, generator=g)
    fut[..., 2] = 1.0
    batch[OBS_PEDESTRIANS_FUTURE] = fut
    batch[OBS_BEV] = (torch.rand(b, 5, args.bev_size, args.bev_size, generator=g) > 0.9).float()
    batch["action"] = torch.rand(b, chunk, 3, generator=g) * 2 - 1
    batch["action_is_pad"] = torch.zeros(b, chunk, dtype=torch.bool)
    return batch


class Runner:
    """One policy with its batch-1 observation, its training batch and its optimizer."""

    def __init__(self, name: str, policy: torch.nn.Module, chunk: int, args: argparse.Namespace) -> None:
        self.name, self.policy = name, policy
        self.obs = {k: v for k, v in make_batch(1, args, chunk).items() if not k.startswith("action")}
        self.train_batch = make_batch(args.batch_size, args, chunk)
        self.opt = torch.optim.AdamW(policy.parameters(), lr=1e-5)
        self.select_ms: list[float] = []
        self.train_s: list[float] = []
        self.batch_size = args.batch_size

    def select_once(self) -> None:
        self.policy.eval()
        self.policy.reset()
        t = time.perf_counter()
        with torch.inference_mode():
            self.policy.select_action(self.obs)
        self.select_ms.append((time.perf_counter() - t) * 1e3)

    def train_once(self) -> None:
        self.policy.train()
        t = time.perf_counter()
        loss, _ = self.policy.forward(self.train_batch)
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        self.opt.step()
        self.train_s.append(time.perf_counter() - t)

    def summary(self) -> dict[str, float]:
        sel = sorted(self.select_ms)
        return {
            "params_M": sum(p.numel() for p in self.policy.parameters()) / 1e6,
            "select_p50_ms": statistics.median(sel) if sel else float("nan"),
            "select_p90_ms": sel[int(0.9 * (len(sel) - 1))] if sel else float("nan"),
            "train_samples_per_s": self.batch_size / statistics.median(self.train_s)
            if self.train_s
            else float("nan"),
        }


def _status_mb(field: str) -> float:
    """A memory field (VmRSS, VmHWM) of /proc/self/status in MB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return float(line.split()[1]) / 1024
    return float("nan")


def _reset_peak_rss() -> None:
    # Linux: writing 5 to clear_refs resets VmHWM (the peak RSS) to the current RSS, so the import-time peak
    # (torch, lerobot) does not mask the policy's own peak.
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        pass


def _peak_memory_child(which: str, args: argparse.Namespace, queue: Any) -> None:
    torch.set_num_threads(args.threads)
    from lerobot.policies.act import modeling_act  # noqa: F401

    import lerobot_parkformer  # noqa: F401  (imports before the baseline so they are not counted)

    _reset_peak_rss()
    base = _status_mb("VmRSS")
    policy = make_parkformer(args) if which == "parkformer" else make_act(args)
    chunk = policy.config.n_future_steps if which == "parkformer" else policy.config.chunk_size
    r = Runner(which, policy, chunk, args)
    for _ in range(3):
        r.select_once()
    sel_peak = _status_mb("VmHWM")
    for _ in range(2):
        r.train_once()
    queue.put(
        {
            "rss_after_imports_MB": base,
            "peak_rss_inference_MB": sel_peak,
            "peak_rss_train_MB": _status_mb("VmHWM"),
            "resettable_peak": Path("/proc/self/clear_refs").exists(),
        }
    )


def peak_memory(which: str, args: argparse.Namespace) -> dict[str, float]:
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_peak_memory_child, args=(which, args, q))
    p.start()
    out = q.get()
    p.join()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--batch-size", type=int, default=8)
    ap.add_argument("--image-size", type=int, default=128)
    ap.add_argument(
        "--bev-size", type=int, default=64, help="side of the GT raster fed with --perception bev_gt"
    )
    ap.add_argument("--select-iters", type=int, default=30)
    ap.add_argument("--train-iters", type=int, default=6)
    ap.add_argument("--perception", choices=("cameras", "bev_gt"), default=None)
    ap.add_argument(
        "--config", default=None, help="a train config JSON whose 'policy' block overrides defaults"
    )
    ap.add_argument("--no-act", action="store_true", help="skip ACT (ParkFormer figures only)")
    ap.add_argument("--no-memory", action="store_true", help="skip the peak-memory child processes")
    ap.add_argument("--json", default=None, help="also write the results to this file")
    args = ap.parse_args()

    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    pf = make_parkformer(args)
    runners = [Runner("parkformer", pf, pf.config.n_future_steps, args)]
    if not args.no_act:
        act = make_act(args)
        runners.append(Runner("act", act, act.config.chunk_size, args))

    # Warm-up (allocator, oneDNN kernels), then interleave the timed iterations.
    for r in runners:
        for _ in range(3):
            r.select_once()
        r.train_once()
        r.select_ms.clear()
        r.train_s.clear()
    for _ in range(args.select_iters):
        for r in runners:
            r.select_once()
    for _ in range(args.train_iters):
        for r in runners:
            r.train_once()

    results: dict[str, Any] = {
        "threads": args.threads,
        "batch_size": args.batch_size,
        "perception": pf.config.perception,
        "config": args.config or "default",
    }
    for r in runners:
        results[r.name] = r.summary()
    if not args.no_memory:
        for r in runners:
            results[r.name].update(peak_memory(r.name, args))
    if "act" in results:
        results["ratio_select_act_over_parkformer"] = (
            results["act"]["select_p50_ms"] / results["parkformer"]["select_p50_ms"]
        )
        results["ratio_train_parkformer_over_act"] = (
            results["parkformer"]["train_samples_per_s"] / results["act"]["train_samples_per_s"]
        )

    for name in ("parkformer", "act"):
        if name in results:
            s = results[name]
            print(
                f"{name:>10}: params {s['params_M']:.2f} M | select_action p50 {s['select_p50_ms']:.1f} ms "
                f"(p90 {s['select_p90_ms']:.1f}) | train {s['train_samples_per_s']:.1f} samples/s"
                + (
                    f" | peak RSS inference {s['peak_rss_inference_MB']:.0f} MB, train {s['peak_rss_train_MB']:.0f} MB"
                    f" (after imports {s['rss_after_imports_MB']:.0f} MB)"
                    if "peak_rss_train_MB" in s
                    else ""
                )
            )
    if "act" in results:
        print(
            f"ratios: select_action ACT/ParkFormer = {results['ratio_select_act_over_parkformer']:.1f}x, "
            f"train samples/s ParkFormer/ACT = {results['ratio_train_parkformer_over_act']:.1f}x "
            f"(threads={args.threads}, batch={args.batch_size})"
        )
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
