"""Synthetic features and batches in the :mod:`gym_parking.features` contract (tests, benchmarks, examples)."""

from __future__ import annotations

from typing import Any

import torch
from lerobot.configs.types import FeatureType, PolicyFeature

from gym_parking.action_bins import ActionBins
from gym_parking.features import (
    ACTION,
    CAMERA_KEYS,
    MAX_PEDESTRIANS,
    NUM_BEV_CLASSES,
    OBS_BEV,
    OBS_DEPTH,
    OBS_GOAL,
    OBS_PEDESTRIANS,
    OBS_PEDESTRIANS_FUTURE,
    OBS_STATE,
    PED_FEATURES,
    PED_FUTURE,
    PED_HISTORY,
    STATE_DIM,
)

from .configuration_parkformer import ParkformerConfig


def policy_features(
    image_size: int = 128, bev_size: int = 64, with_targets: bool = True
) -> tuple[dict[str, PolicyFeature], dict[str, PolicyFeature]]:
    """(input_features, output_features) as ``make_policy`` derives them from a recorded dataset."""
    inputs = {k: PolicyFeature(FeatureType.VISUAL, (3, image_size, image_size)) for k in CAMERA_KEYS}
    inputs[OBS_STATE] = PolicyFeature(FeatureType.STATE, (STATE_DIM,))
    inputs[OBS_GOAL] = PolicyFeature(FeatureType.STATE, (3,))
    inputs[OBS_PEDESTRIANS] = PolicyFeature(FeatureType.STATE, (MAX_PEDESTRIANS, PED_HISTORY, PED_FEATURES))
    inputs[OBS_BEV] = PolicyFeature(FeatureType.STATE, (NUM_BEV_CLASSES, bev_size, bev_size))
    if with_targets:
        inputs[OBS_PEDESTRIANS_FUTURE] = PolicyFeature(FeatureType.STATE, (MAX_PEDESTRIANS, PED_FUTURE, 3))
        inputs[OBS_DEPTH] = PolicyFeature(FeatureType.STATE, (4, image_size // 8, image_size // 8))
    return inputs, {ACTION: PolicyFeature(FeatureType.ACTION, (3,))}


def tiny_config(image_size: int = 64, bev_size: int = 32, **overrides: Any) -> ParkformerConfig:
    """A very small ParkFormer (seconds to overfit on CPU) with every block present."""
    inputs, outputs = policy_features(image_size, bev_size)
    kwargs: dict[str, Any] = dict(
        device="cpu",
        input_features=inputs,
        output_features=outputs,
        backbone_channels=[8, 16, 32],
        depth_bins=12,
        lift_channels=16,
        bev_resolution=20.0 / bev_size,
        bev_channels=[16, 32],
        token_grid=8,
        fusion_token_grid=4,
        d_model=32,
        d_motion=16,
        n_heads=4,
        n_motion_heads=2,
        n_motion_layers=1,
        ped_hidden=16,
        n_encoder_layers=1,
        n_decoder_layers=2,
        dim_feedforward=64,
        dropout=0.0,
        optimizer_lr=1e-3,
    )
    kwargs.update(overrides)
    return ParkformerConfig(**kwargs)


def synthetic_batch(
    batch_size: int,
    image_size: int = 64,
    bev_size: int = 32,
    n_steps: int = 4,
    bins: ActionBins | None = None,
    seed: int = 0,
) -> dict[str, torch.Tensor]:
    """Random observations in the contract's units, with snapped actions (B, n_steps, 3) and all targets."""
    g = torch.Generator().manual_seed(seed)
    b = batch_size
    batch: dict[str, torch.Tensor] = {
        k: torch.rand(b, 3, image_size, image_size, generator=g) for k in CAMERA_KEYS
    }
    batch[OBS_STATE] = torch.randn(b, STATE_DIM, generator=g)
    batch[OBS_GOAL] = torch.cat(
        [torch.rand(b, 2, generator=g) * 16 - 8, torch.rand(b, 1, generator=g) * 6.28 - 3.14], dim=1
    )
    ped = torch.randn(b, MAX_PEDESTRIANS, PED_HISTORY, PED_FEATURES, generator=g)
    present = (torch.rand(b, MAX_PEDESTRIANS, 1, 1, generator=g) > 0.3).float()
    ped = ped * present
    ped[..., -1] = present[..., 0]
    batch[OBS_PEDESTRIANS] = ped
    fut = torch.randn(b, MAX_PEDESTRIANS, PED_FUTURE, 3, generator=g)
    fut[..., 2] = present[..., 0]
    batch[OBS_PEDESTRIANS_FUTURE] = fut
    batch[OBS_BEV] = (torch.rand(b, NUM_BEV_CLASSES, bev_size, bev_size, generator=g) > 0.8).float()
    batch[OBS_DEPTH] = torch.rand(b, 4, image_size // 8, image_size // 8, generator=g) * 14.0
    bins = bins or ActionBins()
    raw = torch.rand(b, n_steps, 3, generator=g) * 2 - 1
    raw[..., 2] = (raw[..., 2] > 0).float()
    batch[ACTION] = torch.from_numpy(bins.snap(raw.numpy()))
    batch[f"{ACTION}_is_pad"] = torch.zeros(b, n_steps, dtype=torch.bool)
    return batch


def observation(batch: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """The batch without actions and training targets (what an env provides)."""
    drop = {ACTION, f"{ACTION}_is_pad", OBS_PEDESTRIANS_FUTURE, OBS_DEPTH}
    return {k: v for k, v in batch.items() if k not in drop}
