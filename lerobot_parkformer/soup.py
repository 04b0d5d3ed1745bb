"""Weight averaging ("model soup") of ParkFormer checkpoints fine-tuned from one parent.

Fine-tunes of one network at a small learning rate stay close to it in weight space, and the uniform average of
their weights is often a better network than any of them (Wortsman et al., 2022, "Model soups"). Here it is a
variance reducer: one 1,500-step fine-tune's training seed alone moves closed-loop lot SR by ~5 points
(docs/benchmark.md, session 19), and a soup averages such seeds out at no inference cost.

Each member was trained with the ``observation.state`` normalization of its own dataset (MEAN_STD; nothing else
is normalized, ``processor_parkformer.py``), so plain averaging would mix weights that read differently scaled
inputs. The normalized state enters the network at one place only, the first linear layer of the ego MLP, so each
member's layer is first rewritten to read the raw state (``W / std``, ``b - W mean / std``), the members are
averaged, and the result is rewritten for the reference member's statistics, whose processor files the soup
keeps. For a single member the soup is that member exactly (tested).

    python -m lerobot_parkformer.soup --members A B C --output DIR

writes a LeRobot ``pretrained_model`` directory (config, weights, processor files) plus ``SOUP.json`` naming the
members, loadable by ``--policy.path=DIR`` and the benchmark.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
from collections.abc import Sequence
from pathlib import Path

import torch
from safetensors.torch import load_file, save_file

EGO_FIRST_LAYER = "model.motion.ego_mlp.net.0"
"""Prefix of the only parameters that read the normalized ``observation.state`` (``EgoPedestrianEncoder``)."""
NORMALIZER_FILE = "policy_preprocessor_step_3_normalizer_processor.safetensors"
STATE_STATS = ("observation.state.mean", "observation.state.std")
# config.json fields that may differ between members (training-only settings); anything else must match.
_TRAINING_ONLY_FIELDS = {
    "pretrained_path",
    "optimizer_lr",
    "optimizer_weight_decay",
    "optimizer_grad_clip_norm",
    "scheduler_warmup_steps",
    "scheduler_decay_steps",
    "scheduler_decay_lr",
    "hold_loss_weight",
    "yield_loss_weight",
    "near_pedestrian_loss_weight",
    "go_loss_weight",
    "start_loss_weight",
    "start_loss_seconds",
    "standstill_speed",
    "steer_change_loss_weight",
    "steer_change_threshold",
    "brake_onset_loss_weight",
    "brake_onset_decel",
    "yield_radius_m",
    "ped_loss_weight",
    "ped_teacher_forcing",
    "depth_loss_weight",
    "bev_seg_loss_weight",
    "ego_state_noise_std",
    "ego_state_knockout",
    "push_to_hub",
    "repo_id",
}


def _state_stats(member: Path) -> tuple[torch.Tensor, torch.Tensor]:
    """The (mean, std) of ``observation.state`` a member was trained with, each (S,)."""
    path = member / NORMALIZER_FILE
    if not path.is_file():
        raise FileNotFoundError(f"soup member {member} has no normalizer statistics ({NORMALIZER_FILE})")
    stats = load_file(str(path))
    missing = [k for k in STATE_STATS if k not in stats]
    if missing:
        raise KeyError(f"soup member {member}: normalizer statistics lack {missing}")
    return stats[STATE_STATS[0]].double(), stats[STATE_STATS[1]].double()


def _check_configs(members: Sequence[Path]) -> dict:
    """The members' common config.json; refuses members whose architecture or tokens differ."""
    configs = []
    for m in members:
        path = m / "config.json"
        if not path.is_file():
            raise FileNotFoundError(f"soup member {m} has no config.json")
        configs.append(json.loads(path.read_text()))
    ref = configs[0]
    if ref.get("type") != "parkformer":
        raise ValueError(
            f"soup member {members[0]} is not a ParkFormer checkpoint (type {ref.get('type')!r})"
        )
    for m, cfg in zip(members[1:], configs[1:], strict=True):
        keys = (set(ref) | set(cfg)) - _TRAINING_ONLY_FIELDS
        differ = sorted(k for k in keys if ref.get(k) != cfg.get(k))
        if differ:
            raise ValueError(
                f"soup member {m} differs from {members[0]} in {differ}: only checkpoints of one architecture, "
                "one token vocabulary and one input layout can be averaged"
            )
    return ref


def soup_state_dict(
    state_dicts: Sequence[dict[str, torch.Tensor]],
    state_stats: Sequence[tuple[torch.Tensor, torch.Tensor]],
    reference_stats: tuple[torch.Tensor, torch.Tensor],
    state_index: Sequence[int],
    weights: Sequence[float] | None = None,
) -> dict[str, torch.Tensor]:
    """The weighted average of ``state_dicts``, the ego MLP's first layer averaged in raw-state coordinates.

    state_dicts: the members' weights (same keys and shapes). state_stats: each member's (mean, std) of the full
    ``observation.state`` (S,). reference_stats: the (mean, std) the soup will be run with. state_index: the
    ``ego_state_indices`` the first layer reads (its weight is (hidden, len(state_index))). weights: one
    non-negative number per member (uniform if None), normalized to sum to 1.
    """
    n = len(state_dicts)
    if n == 0:
        raise ValueError("a soup needs at least one member")
    if len(state_stats) != n:
        raise ValueError(f"{n} state dicts but {len(state_stats)} sets of state statistics")
    w = (
        torch.full((n,), 1.0 / n, dtype=torch.float64)
        if weights is None
        else torch.tensor(weights, dtype=torch.float64)
    )
    if w.shape != (n,) or not torch.isfinite(w).all() or (w < 0).any() or w.sum() <= 0:
        raise ValueError(
            f"soup weights must be {n} finite non-negative numbers with a positive sum, got {weights}"
        )
    w = w / w.sum()
    keys = list(state_dicts[0])
    for i, sd in enumerate(state_dicts[1:], start=1):
        if set(sd) != set(keys):
            raise ValueError(f"soup member {i} has other parameter names than member 0")
        for k in keys:
            if sd[k].shape != state_dicts[0][k].shape:
                raise ValueError(
                    f"soup member {i}: parameter {k} has shape {tuple(sd[k].shape)}, "
                    f"member 0 {tuple(state_dicts[0][k].shape)}"
                )
    idx = list(state_index)
    w_key, b_key = f"{EGO_FIRST_LAYER}.weight", f"{EGO_FIRST_LAYER}.bias"
    if w_key not in state_dicts[0] or b_key not in state_dicts[0]:
        raise KeyError(f"the checkpoints have no {EGO_FIRST_LAYER} layer: not a ParkFormer state dict")
    out: dict[str, torch.Tensor] = {}
    for k in keys:
        if k in (w_key, b_key):
            continue
        ref = state_dicts[0][k]
        if not ref.is_floating_point():  # e.g. BatchNorm's num_batches_tracked: not averaged
            out[k] = ref.clone()
            continue
        acc = sum(wi * sd[k].double() for wi, sd in zip(w.tolist(), state_dicts, strict=True))
        out[k] = acc.to(ref.dtype)
    # First ego layer: y = W (x - mean) / std + b = (W / std) x + (b - W (mean / std)) in raw x.
    raw_w = torch.zeros_like(state_dicts[0][w_key], dtype=torch.float64)
    raw_b = torch.zeros_like(state_dicts[0][b_key], dtype=torch.float64)
    for wi, sd, (mean, std) in zip(w.tolist(), state_dicts, state_stats, strict=True):
        m, s = mean.double()[idx], std.double()[idx]
        layer_w = sd[w_key].double() / s
        raw_w += wi * layer_w
        raw_b += wi * (sd[b_key].double() - layer_w @ m)
    ref_m, ref_s = reference_stats[0].double()[idx], reference_stats[1].double()[idx]
    out[w_key] = (raw_w * ref_s).to(state_dicts[0][w_key].dtype)
    out[b_key] = (raw_b + raw_w @ ref_m).to(state_dicts[0][b_key].dtype)
    return {k: out[k] for k in keys}


def make_soup(
    members: Sequence[str | Path], output: str | Path, weights: Sequence[float] | None = None
) -> Path:
    """Average ``members`` (``pretrained_model`` dirs, the first is the reference) into the directory ``output``."""
    paths = [Path(m) for m in members]
    for p in paths:
        if not (p / "model.safetensors").is_file():
            raise FileNotFoundError(
                f"soup member {p} is not a pretrained_model directory (no model.safetensors)"
            )
    config = _check_configs(paths)
    out = Path(output)
    if out.exists() and any(out.iterdir()):
        raise FileExistsError(f"soup output {out} exists and is not empty")
    state_dicts = [load_file(str(p / "model.safetensors")) for p in paths]
    stats = [_state_stats(p) for p in paths]
    soup = soup_state_dict(state_dicts, stats, stats[0], config["ego_state_indices"], weights)
    out.mkdir(parents=True, exist_ok=True)
    save_file(soup, str(out / "model.safetensors"))
    for f in sorted(paths[0].iterdir()):
        if f.name.startswith(("policy_preprocessor", "policy_postprocessor")) or f.name == "config.json":
            shutil.copy2(f, out / f.name)
    record = {
        "members": [str(p.resolve()) for p in paths],
        "member_sha256": [hashlib.sha256((p / "model.safetensors").read_bytes()).hexdigest() for p in paths],
        "weights": None if weights is None else [float(x) for x in weights],
        "reference_member": str(paths[0].resolve()),
        "method": "uniform average of weights; the ego MLP's first layer averaged in raw observation.state "
        "coordinates and re-expressed for the reference member's normalizer statistics",
    }
    (out / "SOUP.json").write_text(json.dumps(record, indent=2) + "\n")
    return out


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m lerobot_parkformer.soup",
        description="Average ParkFormer checkpoints fine-tuned from one parent into one checkpoint (a model soup).",
    )
    parser.add_argument(
        "--members", nargs="+", required=True, help="pretrained_model dirs; the first is the reference"
    )
    parser.add_argument("--output", required=True, help="new directory for the soup checkpoint")
    parser.add_argument(
        "--weights", nargs="+", type=float, default=None, help="one weight per member (default uniform)"
    )
    args = parser.parse_args(argv)
    if args.weights is not None and len(args.weights) != len(args.members):
        parser.error(f"--weights needs one number per member ({len(args.members)}), got {len(args.weights)}")
    out = make_soup(args.members, args.output, args.weights)
    print(f"soup of {len(args.members)} checkpoints written to {out}")


if __name__ == "__main__":
    main()
