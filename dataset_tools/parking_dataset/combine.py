"""Combine recorded datasets into one training dataset (``parking-dataset combine``).

lerobot-train reads one dataset (LeRobot 0.6.1 has deactivated ``MultiLeRobotDataset``), so DAgger's aggregate
(the expert's demonstrations plus the policy-driven, expert-labelled episodes) is written as a new dataset: the
sources' frames and videos merged by :func:`parking_dataset.merge.merge_segments` (LeRobot's aggregation), the
sources' episode records concatenated (each tagged with its source), and ``meta/parking_dataset.json`` listing what
was combined. The sources must share features, action bins and camera rig; they are left untouched.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from gym_parking.action_bins import ACTION_BINS_RELPATH

from .card import write_card
from .merge import merge_segments
from .metadata import DATASET_RELPATH, EPISODES_RELPATH, RIG_RELPATH, TRIM_KEY, read_meta_json
from .settings import FORMAT_VERSION, generator_version


class CombineError(ValueError):
    """The sources cannot be combined (missing metadata, different bins, rig or features)."""


def combine_datasets(
    sources: list[tuple[str, Path]], repo_id: str, out_root: Path, overwrite: bool = False
) -> Path:
    """Write the datasets ``sources`` ((repo_id, root) pairs, in episode order) as one dataset at ``out_root``.

    Raises:
        CombineError: fewer than two sources, a source without our metadata, or sources that differ in action bins,
            camera rig or features (LeRobot's own check).
        FileExistsError: ``out_root`` exists and ``overwrite`` is False.
    """
    if len(sources) < 2:
        raise CombineError(f"combine needs at least two source datasets, got {len(sources)}")
    roots = [Path(root) for _, root in sources]
    if any(r.resolve() == Path(out_root).resolve() for r in roots):
        raise CombineError(f"the output {out_root} is one of the sources")
    if Path(out_root).exists() and not overwrite:
        raise FileExistsError(f"{out_root} exists; pass --overwrite to replace it")
    bins = [
        (r / ACTION_BINS_RELPATH).read_text() if (r / ACTION_BINS_RELPATH).is_file() else None for r in roots
    ]
    if bins[0] is None or any(b != bins[0] for b in bins):
        raise CombineError(
            f"the sources' {ACTION_BINS_RELPATH} differ or are missing: actions would not mean the same"
        )
    rigs = [read_meta_json(r, RIG_RELPATH, CombineError) for r in roots]
    if any(rig != rigs[0] for rig in rigs):
        raise CombineError(f"the sources' camera rigs ({RIG_RELPATH}) differ")
    episode_files = [read_meta_json(r, EPISODES_RELPATH, CombineError) for r in roots]
    dataset_files = [read_meta_json(r, DATASET_RELPATH, CombineError) for r in roots]

    out_root = Path(out_root)
    staging = out_root.with_name(f".{out_root.name}.combining")
    if staging.exists():
        shutil.rmtree(staging)
    try:
        merge_segments(roots, repo_id, staging)
    except (ValueError, KeyError) as err:
        shutil.rmtree(staging, ignore_errors=True)
        raise CombineError(f"LeRobot cannot aggregate the sources: {err}") from err
    episodes, rejected, combined_from = [], [], []
    offset = 0
    for (src_repo, root), eps, info in zip(sources, episode_files, dataset_files, strict=True):
        for e in eps["episodes"]:
            episodes.append({**e, "episode_index": e["episode_index"] + offset, "source": src_repo})
        for e in eps.get("rejected", []):
            rejected.append({**e, "episode_index": e["episode_index"] + offset, "source": src_repo})
        offset += len(eps["episodes"])
        combined_from.append(
            {
                "repo_id": src_repo,
                "root": str(root),
                "episodes": len(eps["episodes"]),
                **{
                    k: info[k]
                    for k in ("settings", "settings_fingerprint", "expert", "combined_from", TRIM_KEY)
                    if k in info
                },
            }
        )
    return commit_staged_dataset(
        staging,
        out_root,
        repo_id,
        bins_from=roots[0],
        rig=rigs[0],
        episodes={"format_version": FORMAT_VERSION, "episodes": episodes, "rejected": rejected},
        info={
            "format_version": FORMAT_VERSION,
            "generator": "parking_dataset combine (lerobot_parkformer)",
            "generator_version": generator_version(),
            "combined_from": combined_from,
        },
    )


def commit_staged_dataset(
    staging: Path,
    out_root: Path,
    repo_id: str,
    bins_from: Path,
    rig: dict[str, Any],
    episodes: dict[str, Any],
    info: dict[str, Any],
) -> Path:
    """Finish a dataset that LeRobot has written into ``staging`` (``combine``, ``trim``): our metadata files (the
    action bins copied from the dataset at ``bins_from``, the rig, the episode records, ``info``) and the card, then
    replace ``out_root`` with it in one rename. Returns ``out_root``."""
    (staging / ACTION_BINS_RELPATH).parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(bins_from / ACTION_BINS_RELPATH, staging / ACTION_BINS_RELPATH)
    (staging / RIG_RELPATH).write_text(json.dumps(rig, indent=2))
    (staging / EPISODES_RELPATH).write_text(json.dumps(episodes, indent=1))
    (staging / DATASET_RELPATH).write_text(json.dumps(info, indent=2))
    write_card(staging, repo_id)
    if out_root.exists():
        shutil.rmtree(out_root)
    out_root.parent.mkdir(parents=True, exist_ok=True)
    staging.rename(out_root)
    return out_root
