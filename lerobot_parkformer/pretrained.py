"""Checkpoints that ship inside the package (small CPU-trained policies, for the README's main job).

Each lives in ``lerobot_parkformer/pretrained/<name>/`` as a LeRobot ``pretrained_model`` directory (config,
weights, processor files, ``train_config.json``) plus ``TRAINING.md`` (command, seed, data, budget) and
``train.log`` (the lerobot-train log). Load one like any checkpoint::

    from lerobot_parkformer.pretrained import embedded_checkpoint
    path = embedded_checkpoint()          # pass to --policy.path / make_policy / the benchmark
"""

from __future__ import annotations

from pathlib import Path

PRETRAINED_DIR = Path(__file__).parent / "pretrained"
DEFAULT_CHECKPOINT = "parkformer_bev_opening_cpu"
"""ParkFormer with ground-truth BEV perception: ``parkformer_bev_cpu`` (the CPU recipe
``configs/parkformer_bev_cpu.json``) after six DAgger rounds (``configs/parkformer_bev_dagger_cpu.json``,
``bench/dagger_round.sh``; the fourth with plain cross-entropy on standing holds, the fifth with street episodes
whose parking lane ends right beside the target, the sixth on fresh data of the shift-and-go expert only), trained
on for 3,500 more steps of the sixth round's data (``parkformer_bev_dagger6_5k_cpu``), then fine-tuned 1,500
steps with a round of lot episodes it drove from starts with the slot ahead (``parkformer_bev_ahead_cpu``), then
fine-tuned 1,500 steps with the steering keyframes up-weighted 3x on street demonstrations of the expert with a
wider opening (``--expert-opening-margin 0.5``) and a fixed-label slot-ahead lot round (see its ``TRAINING.md``).
``parkformer_bev_dagger1_cpu``, ``parkformer_bev_dagger3_cpu``, ``parkformer_bev_dagger4_cpu``,
``parkformer_bev_dagger5_cpu``, ``parkformer_bev_dagger6_cpu``, ``parkformer_bev_dagger6_5k_cpu`` and
``parkformer_bev_ahead_cpu`` still ship."""

STACK_CHECKPOINT = "parkformer_bev_stack_cpu"
"""The project's best closed-loop configuration so far, *not* ParkFormer alone: a 1,000-step mirror-augmented
fine-tune of the default (session 53's re-trained control) under session 48's decoding options and test-time rules
(``decoding="steer_mean"``, the pedestrian guard ``arc_resume`` with a 2 m look-ahead and a stall breaker, the
obstacle brake, the park hold, the lot-only mirror ensemble), all set in its ``config.json``. The benchmark names
the rules under its table. See its ``TRAINING.md`` and ``docs/benchmark.md`` "Results (session 54)"."""


def available_checkpoints() -> list[str]:
    """Names of the embedded checkpoints."""
    if not PRETRAINED_DIR.is_dir():
        return []
    return sorted(p.name for p in PRETRAINED_DIR.iterdir() if (p / "config.json").is_file())


def embedded_checkpoint(name: str = DEFAULT_CHECKPOINT) -> Path:
    """Directory of the embedded checkpoint ``name`` (a LeRobot ``pretrained_model`` dir)."""
    path = PRETRAINED_DIR / name
    missing = [f for f in ("config.json", "model.safetensors") if not (path / f).is_file()]
    if missing:
        raise FileNotFoundError(
            f"Embedded checkpoint {name!r} is incomplete or absent at {path} (missing {missing}); "
            f"available: {available_checkpoints()}"
        )
    return path
