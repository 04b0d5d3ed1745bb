"""The mirror image of a policy batch, and the token permutation that goes with it (``mirror_ensemble``).

The parking lot and the car's kinematics are symmetric under a reflection along the ego's longitudinal axis
(ego-frame y -> -y): the mirror image of an observation is another observation of the same kind of world, and the
right control for it is the same pedal and gear with the steer negated. A network trained on finite data need not
respect this: the default checkpoint steers its final reverse slightly to one side from either approach, and its
lot runs end with a heading error of one sign (``bench/mirror_probe.py``). ``mirror_ensemble`` decodes each control
token from the mixture of the network's distribution for the observation and its distribution for the mirror
image, with the steer bins of the second mapped back (:func:`mirror_token_permutation`); that mixture is exactly
symmetric.

Everything here works on the policy's batch, after the preprocessor: only ``observation.state`` is normalized
there (MEAN_STD), so its steer entry is mirrored in raw units and normalized again.
"""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor

from gym_parking.env import TASK_DESCRIPTIONS
from gym_parking.features import (
    CAMERA_KEYS,
    OBS_BEV,
    OBS_DEPTH,
    OBS_GOAL,
    OBS_PEDESTRIANS,
    OBS_PEDESTRIANS_FUTURE,
    OBS_STATE,
    PED_FEATURE_NAMES,
    PED_FUTURE_NAMES,
    STATE_NAMES,
)
from gym_parking.rig import CAMERA_NAMES

from .tokenizer import ControlTokenizer

_STEER = STATE_NAMES.index("steer_angle")
_GOAL_MIRRORED = (1, 2)  # y and psi
_PED_MIRRORED = tuple(PED_FEATURE_NAMES.index(n) for n in ("y", "vy", "ay"))
_PED_FUTURE_MIRRORED = (PED_FUTURE_NAMES.index("y"),)
_SWAPPED_CAMERAS = {"left": "right", "right": "left"}


def mirror_batch(batch: dict[str, Any], state_mean: Tensor, state_std: Tensor) -> dict[str, Any]:
    """The policy batch seen in a mirror along the ego's longitudinal axis (ego y -> -y).

    Args:
        batch: the policy's batch (B rows). ``observation.state`` (B, 4) normalized with ``state_mean`` and
            ``state_std`` (4,) each; every other observation in its own units.

    Returns:
        A new dict with the same keys: the steer angle negated (in raw units); ``observation.goal`` y and psi
        negated; ``observation.pedestrians`` y, vy and ay negated (and the future's y); ``observation.bev``
        (B, 5, rows, cols) or bit-packed (B, rows, cols) with its columns (ego y) reversed, exact on the grid's
        symmetric y extent; the cameras (B, 3, H, W) flipped left-right with left and right swapped, and
        ``observation.depth`` (B, 4, h, w) the same way. Other keys are copied as they are.
    """
    out = dict(batch)
    state = batch[OBS_STATE].float()
    mean, std = state_mean.to(state.device).float(), state_std.to(state.device).float()
    steer = state[:, _STEER] * std[_STEER] + mean[_STEER]
    state = state.clone()
    state[:, _STEER] = (-steer - mean[_STEER]) / std[_STEER]
    out[OBS_STATE] = state
    goal = batch[OBS_GOAL].clone()
    goal[:, list(_GOAL_MIRRORED)] = -goal[:, list(_GOAL_MIRRORED)]
    out[OBS_GOAL] = goal
    for key, idx in ((OBS_PEDESTRIANS, _PED_MIRRORED), (OBS_PEDESTRIANS_FUTURE, _PED_FUTURE_MIRRORED)):
        if key in batch:
            peds = batch[key].clone()
            peds[..., list(idx)] = -peds[..., list(idx)]
            out[key] = peds + 0.0  # -0.0 -> 0.0: absent rows stay all zero
    if OBS_BEV in batch:
        out[OBS_BEV] = batch[OBS_BEV].flip(-1)
    if all(k in batch for k in CAMERA_KEYS):
        for key, name in zip(CAMERA_KEYS, CAMERA_NAMES, strict=True):
            source = CAMERA_KEYS[CAMERA_NAMES.index(_SWAPPED_CAMERAS.get(name, name))]
            out[key] = batch[source].flip(-1)
    if OBS_DEPTH in batch:
        order = [CAMERA_NAMES.index(_SWAPPED_CAMERAS.get(n, n)) for n in CAMERA_NAMES]
        out[OBS_DEPTH] = batch[OBS_DEPTH][:, order].flip(-1)
    return out


def scenario_rows(batch: dict[str, Any], scenarios: list[str], needed_by: str) -> Tensor:
    """(B,) bool: the batch's samples whose ``task`` string is the task of one of ``scenarios``
    (``gym_parking.env.TASK_DESCRIPTIONS`` keys).

    Raises:
        ValueError: the batch has no ``task`` list with one string per sample (``needed_by`` names the option).
    """
    n = batch[OBS_STATE].shape[0]
    tasks = batch.get("task")
    if not isinstance(tasks, (list, tuple)) or len(tasks) != n:
        raise ValueError(
            f"{needed_by} needs the batch's 'task' strings (one per sample) to find the samples of {scenarios}"
        )
    wanted = {TASK_DESCRIPTIONS[s] for s in scenarios}
    return torch.tensor([t in wanted for t in tasks], dtype=torch.bool, device=batch[OBS_STATE].device)


def where_rows(rows: Tensor, chosen: dict[str, Any], batch: dict[str, Any]) -> dict[str, Any]:
    """``batch`` with the (B,) ``rows`` of every tensor that ``chosen`` holds anew (not the same object) taken from
    ``chosen``; every other entry as in ``batch``."""
    out = dict(batch)
    for key, value in chosen.items():
        if isinstance(value, Tensor) and value is not batch.get(key):
            pick = rows.view(-1, *([1] * (value.ndim - 1)))
            out[key] = torch.where(pick, value.to(batch[key].dtype), batch[key])
    return out


def paired_batch(batch: dict[str, Any], mirrored: dict[str, Any]) -> dict[str, Any]:
    """``batch`` (B rows) followed by ``mirrored`` (B rows): tensors concatenated on dim 0, lists joined."""
    out: dict[str, Any] = {}
    for key, value in batch.items():
        if isinstance(value, Tensor):
            out[key] = torch.cat([value, mirrored[key]], dim=0)
        elif isinstance(value, list):
            out[key] = value + list(mirrored[key])
        else:
            out[key] = value
    return out


def row_permutations(perm: Tensor, rows: Tensor) -> Tensor:
    """(B, vocab) long: ``perm`` (vocab,) on the (B,) ``rows``, the identity on the others (samples paired with
    themselves rather than with their mirror image)."""
    identity = torch.arange(perm.numel(), device=perm.device)
    return torch.where(rows[:, None].to(perm.device), perm[None], identity[None])


def mirror_token_permutation(tokenizer: ControlTokenizer) -> Tensor:
    """(vocab,) long: the id of each token's mirror image: steer bin i -> bin n - 1 - i, every other id itself.

    Raises:
        ValueError: the steer bins are not symmetric about 0 (then the reversed bin is not the negated steer).
    """
    steer = tokenizer.axis_values(1)
    if not torch.allclose(steer, -steer.flip(0), atol=1e-6):
        raise ValueError(
            "mirror_ensemble needs steer bins symmetric about 0 (bin n - 1 - i = -bin i); the dataset's "
            f"steer bins are not: {steer.tolist()}"
        )
    perm = torch.arange(tokenizer.vocab_size)
    lo, hi = tokenizer.id_range(1)
    perm[lo:hi] = torch.arange(hi - 1, lo - 1, -1)
    return perm
