"""Keep only the part of each episode near its target slot (``parking-dataset trim``).

A DAgger round's labels matter most where the run is decided: the last metres into the slot set the final heading
error, while its first leg (the gear change at the slot-ahead starts) is where its relabelled holds taught the
policy to freeze (session 28, ``docs/benchmark.md``). ``trim`` writes a copy of a recorded dataset in which every
episode starts at its first frame whose goal (``observation.goal``, the slot centre in the ego frame) lies within
``goal_within_m`` metres of the ego centre and runs to the episode's end; episodes that never come that close are
left out. Frames are copied unchanged through LeRobot's own writer (``LeRobotDataset.create`` / ``add_frame`` /
``save_episode``), so ``frame_index`` and ``timestamp`` restart at 0 and the statistics are recomputed; an
episode whose tail is a single frame is left out too (:data:`MIN_EPISODE_FRAMES`). The policy
reads no observation history (``observation_delta_indices`` is None) and its action chunk is padded at an episode's
end, so a trimmed episode trains exactly like the same frames inside the full one.

Only datasets without video features are supported (the BEV datasets, ``--no-cameras``): copying camera frames
would mean decoding and re-encoding every video, which changes the pixels.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import numpy as np
from lerobot.datasets.lerobot_dataset import LeRobotDataset
from lerobot.utils.constants import DEFAULT_FEATURES

from gym_parking.action_bins import ACTION_BINS_RELPATH
from gym_parking.features import OBS_GOAL

from .combine import commit_staged_dataset
from .metadata import DATASET_RELPATH, EPISODES_RELPATH, RIG_RELPATH, TRIM_KEY, read_meta_json
from .settings import FORMAT_VERSION, generator_version

MIN_EPISODE_FRAMES = 2
"""Fewest frames a trimmed episode keeps: LeRobot's per-episode statistics of a single frame have other shapes than
those of longer episodes and cannot be aggregated with them (``compute_stats``), so shorter tails are left out."""


class TrimError(ValueError):
    """The source cannot be trimmed (not a recorded parking dataset, video features, no episode left)."""


def first_frame_within(goal: np.ndarray, radius_m: float) -> int | None:
    """Index of the first frame whose goal ``goal[:, :2]`` (ego frame, m) is within ``radius_m`` of the ego
    centre, or None if no frame is. ``goal``: ``(T, 3)`` = (x, y, psi) per frame."""
    goal = np.asarray(goal, dtype=np.float64)
    if goal.ndim != 2 or goal.shape[1] < 2:
        raise ValueError(f"goal must have shape (T, 3), got {goal.shape}")
    near = np.flatnonzero(np.hypot(goal[:, 0], goal[:, 1]) <= radius_m)
    return int(near[0]) if near.size else None


def trim_dataset(
    source: tuple[str, Path], repo_id: str, out_root: Path, goal_within_m: float, overwrite: bool = False
) -> Path:
    """Write the episodes of ``source`` ((repo_id, root)) from their first frame within ``goal_within_m`` metres of
    the goal to their end, as a new dataset ``repo_id`` at ``out_root``.

    Returns:
        ``out_root``.

    Raises:
        TrimError: the source is not a recorded parking dataset, has video features, or no episode comes within
            the radius; a radius that is not a positive finite number.
        FileExistsError: ``out_root`` exists and ``overwrite`` is False.
    """
    src_repo, src_root = source[0], Path(source[1])
    if not (np.isfinite(goal_within_m) and goal_within_m > 0):
        raise TrimError(f"goal_within_m must be a positive number of metres, got {goal_within_m}")
    out_root = Path(out_root)
    if out_root.resolve() == src_root.resolve():
        raise TrimError(f"the output {out_root} is the source")
    if out_root.exists() and not overwrite:
        raise FileExistsError(f"{out_root} exists; pass --overwrite to replace it")
    rig = read_meta_json(src_root, RIG_RELPATH, TrimError)
    episodes_file = read_meta_json(src_root, EPISODES_RELPATH, TrimError)
    dataset_file = read_meta_json(src_root, DATASET_RELPATH, TrimError)
    if not (src_root / ACTION_BINS_RELPATH).is_file():
        raise TrimError(f"{src_root} is not a recorded parking dataset: {ACTION_BINS_RELPATH} is missing")

    src = LeRobotDataset(src_repo, root=src_root)
    if src.meta.video_keys:
        raise TrimError(
            f"trim copies frames unchanged and supports datasets without videos only; {src_root} has video "
            f"features {src.meta.video_keys} (record the round with --no-cameras)"
        )
    if OBS_GOAL not in src.meta.features:
        raise TrimError(f"{src_root} has no {OBS_GOAL} feature: the distance to the goal is unknown")
    records = episodes_file["episodes"]
    if len(records) != src.meta.total_episodes:
        raise TrimError(
            f"{EPISODES_RELPATH} describes {len(records)} episodes, the dataset has {src.meta.total_episodes}"
        )
    keys = [k for k in src.meta.features if k not in DEFAULT_FEATURES]
    # The parquet files store some features wider than declared (the uint8 BEV reads back as int64): cast back to
    # the declared dtype, which LeRobot's writer checks; the values are those recorded.
    dtypes = {k: np.dtype(src.meta.features[k]["dtype"]) for k in keys}
    frames = src.hf_dataset.with_format("numpy")
    tasks = {int(i): str(t) for t, i in zip(src.meta.tasks.index, src.meta.tasks["task_index"], strict=True)}

    staging = out_root.with_name(f".{out_root.name}.trimming")
    if staging.exists():
        shutil.rmtree(staging)
    out = LeRobotDataset.create(
        repo_id=repo_id,
        fps=src.meta.fps,
        features={k: src.meta.features[k] for k in keys},
        root=staging,
        robot_type=src.meta.robot_type,
        use_videos=False,
    )
    kept: list[dict[str, Any]] = []
    dropped: list[dict[str, Any]] = []
    frames_kept = 0
    try:
        for ep in range(src.meta.total_episodes):
            lo = int(src.meta.episodes["dataset_from_index"][ep])
            hi = int(src.meta.episodes["dataset_to_index"][ep])
            episode = frames[lo:hi]
            start = first_frame_within(episode[OBS_GOAL], goal_within_m)
            record = records[ep]
            if start is None or hi - lo - start < MIN_EPISODE_FRAMES:
                dropped.append({**record, "source_episode_index": ep})
                continue
            for t in range(start, hi - lo):
                out.add_frame(
                    {k: episode[k][t].astype(dtypes[k], copy=False) for k in keys}
                    | {"task": tasks[int(episode["task_index"][t])]}
                )
            out.save_episode()
            frames_kept += hi - lo - start
            kept.append(
                {
                    **record,
                    "episode_index": len(kept),
                    "source_episode_index": ep,
                    "source_frames": [start, hi - lo],
                }
            )
        if not kept:
            raise TrimError(f"no episode of {src_root} comes within {goal_within_m} m of its goal")
        out.finalize()
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    info = {
        **dataset_file,
        "generator": "parking_dataset trim (lerobot_parkformer)",
        "generator_version": generator_version(),
        TRIM_KEY: {
            "source": src_repo,
            "root": str(src_root),
            "goal_within_m": goal_within_m,
            "source_episodes": src.meta.total_episodes,
            "source_frames": src.meta.total_frames,
            "episodes": len(kept),
            "frames": frames_kept,
        },
    }
    # The source's rejected seeds belong to the source's episode numbering; they stay in the source's file.
    episodes = {"format_version": FORMAT_VERSION, "episodes": kept, "rejected": [], "dropped": dropped}
    return commit_staged_dataset(staging, out_root, repo_id, src_root, rig, episodes, info)
