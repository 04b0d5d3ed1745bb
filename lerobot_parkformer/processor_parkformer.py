"""Pre- and post-processing pipelines of the ParkFormer policy."""

from __future__ import annotations

from typing import Any

import torch
from lerobot.processor import (
    NormalizerProcessorStep,
    PolicyAction,
    PolicyProcessorPipeline,
    make_default_policy_processor_steps,
    make_policy_processor_pipelines,
)

from .configuration_parkformer import ParkformerConfig


def make_parkformer_pre_post_processors(
    config: ParkformerConfig,
    dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None,
) -> tuple[
    PolicyProcessorPipeline[dict[str, Any], dict[str, Any]],
    PolicyProcessorPipeline[PolicyAction, PolicyAction],
]:
    """LeRobot's standard pipelines with a normalizer restricted to ``config.normalized_observation_keys``.

    Pre: rename -> add batch dim -> device -> normalize (MEAN_STD on ``observation.state`` only; images,
    goal, pedestrians, BEV and depth pass through untouched so that their geometry survives; actions are
    IDENTITY because they are tokenized over the dataset's bins).
    Post: unnormalize (IDENTITY for the action) -> cpu. The step names are LeRobot's defaults, so
    ``lerobot-train --resume`` and checkpoint loading find them.
    """
    steps = make_default_policy_processor_steps(config, dataset_stats)
    normalize = NormalizerProcessorStep(
        features={**config.input_features, **config.output_features},
        norm_map=config.normalization_mapping,
        stats=dataset_stats,
        normalize_observation_keys=set(config.normalized_observation_keys),
    )
    return make_policy_processor_pipelines(
        [steps.rename_observations, steps.add_batch_dim, steps.to_device, normalize],
        [steps.unnormalize, steps.to_cpu],
    )
