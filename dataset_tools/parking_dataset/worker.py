"""Record one segment: drive its episode slots, keep the episodes that pass the quality filter, and write them with
LeRobot's own writer (``LeRobotDataset.create`` / ``add_frame`` / ``save_episode`` / ``finalize``).

Runs in a worker process (or in the main process with ``--workers 0``).
"""

from __future__ import annotations

import os
import shutil
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lerobot.datasets.lerobot_dataset import LeRobotDataset

from gym_parking import MAX_EPISODE_STEPS
from gym_parking.env import TASK_DESCRIPTIONS, ParkingEnv
from gym_parking.features import BEV_GT_SPEC, lerobot_dataset_features

from .drivers import driver_for
from .episode import Driver, make_env, rollout
from .settings import FPS, ROBOT_TYPE, RecordSettings
from .shards import PROGRESS, SEGMENT_RECORD, Segment, write_json_atomic

_progress_queue = None


class QualityFilterError(RuntimeError):
    """An episode slot found no seed whose episode passes the quality filter."""


def quiet_libraries() -> None:
    """Silence the per-episode chatter of the encoder (SVT-AV1), libav, LeRobot and datasets; keep errors."""
    import logging

    import av.logging
    import datasets

    os.environ.setdefault("SVT_LOG", "1")  # SVT-AV1 reads it when an encoder starts: errors only
    av.logging.set_level(av.logging.ERROR)
    # LeRobot hands logging back to FFmpeg's own printer after each file (restore_default_callback), which then
    # prints at FFmpeg's level: lower that too.
    av.logging.set_libav_level(av.logging.ERROR)
    datasets.disable_progress_bars()
    for name in ("lerobot", "libav"):
        logging.getLogger(name).setLevel(logging.WARNING)


def init_worker(queue: Any, parent_pid: int | None = None) -> None:
    """Process-pool initializer: remember where to report progress; keep each worker on one core.

    ``parent_pid``: set in a pool's worker processes (not when the recorder records in its own process): the
    recorder's pid; the worker exits when that process is gone.
    """
    global _progress_queue
    _progress_queue = queue
    if parent_pid is not None:
        # Do not outlive the recorder that started us (see exit_with_parent).
        from lerobot_parkformer.procutil import exit_with_parent

        exit_with_parent(parent_pid)
    quiet_libraries()
    # Two workers on two cores: nested thread pools (OpenCV in the renderer, torch) only add contention.
    import cv2
    import torch

    cv2.setNumThreads(1)
    torch.set_num_threads(1)


def dataset_features(settings: RecordSettings) -> dict[str, dict]:
    """The LeRobot features of a recording with these settings (from the shared feature contract)."""
    return lerobot_dataset_features(
        tuple(settings.image_size),
        use_videos=True,
        cameras=settings.cameras,
        bev_shape=BEV_GT_SPEC.shape if settings.bev else None,
        depth=settings.depth,
        pedestrians_future=True,
    )


@dataclass(frozen=True)
class SegmentJob:
    """Everything a worker needs to record one segment."""

    segment: Segment
    settings: RecordSettings
    partial_dir: Path
    final_dir: Path
    repo_id: str


def _reason_kind(reason: str) -> str:
    """``termination=collision`` stays as it is; numeric reasons keep only their name."""
    return reason if reason.startswith("termination") else reason.split("=")[0]


def _report(kind: str, **data: Any) -> None:
    if _progress_queue is not None:
        _progress_queue.put((kind, data))


ENCODER_QUEUE_FRAMES = 2 * MAX_EPISODE_STEPS + 10
"""Frames per camera the streaming encoder may buffer: more than the longest episode (the env truncates at
``MAX_EPISODE_STEPS``; the recorder's ``max_steps`` can only shorten episodes)."""


def record_segment(job: SegmentJob) -> dict[str, Any]:
    """Record a segment into ``job.partial_dir``, finalize it and rename it to ``job.final_dir``.

    Returns:
        The segment record (also written to ``<final_dir>/parking_segment.json``): kept episodes with their seeds and
        outcomes, the rejected seeds with the reason, frame count and timings.

    Raises:
        QualityFilterError: a slot found no episode that passes the quality filter within ``max_attempts`` seeds.
    """
    settings = job.settings
    started = time.perf_counter()
    if job.partial_dir.exists():
        shutil.rmtree(job.partial_dir)
    job.partial_dir.parent.mkdir(parents=True, exist_ok=True)
    dataset = LeRobotDataset.create(
        repo_id=f"{job.repo_id}-{job.segment.name}",
        fps=FPS,
        features=dataset_features(settings),
        root=job.partial_dir,
        robot_type=ROBOT_TYPE,
        use_videos=True,
        video_backend="pyav",
        # One encoder thread: the workers already occupy every core.
        encoder_threads=1,
        # Encode frames as they are added (LeRobot's streaming encoder) instead of writing a PNG per camera frame
        # and reading them all back at save_episode: measured 1.6x faster on this machine. Only frames of an
        # episode that passed the quality filter are ever added, so nothing needs to be discarded mid-stream.
        streaming_encoding=True,
        # A whole episode is added at once, faster than the encoder drains it, and LeRobot's streaming encoder
        # DROPS frames when its queue is full: the queue must hold a full episode.
        encoder_queue_maxsize=ENCODER_QUEUE_FRAMES,
    )
    driver: Driver = driver_for(settings)
    envs: dict[str, ParkingEnv] = {}
    kept: list[dict[str, Any]] = []
    rejected: list[dict[str, Any]] = []
    frames_total = 0
    sim_s = 0.0
    write_s = 0.0
    for slot in job.segment.slots:
        env = envs.get(slot.scenario) or envs.setdefault(slot.scenario, make_env(slot.scenario, settings))
        for attempt in range(settings.max_attempts):
            seed = slot.seed(settings.seed, attempt)
            t0 = time.perf_counter()
            recording = rollout(env, driver, seed, settings)
            sim_s += time.perf_counter() - t0
            outcome = recording.outcome
            reason = settings.quality.rejection_reason(
                outcome.termination, outcome.position_error, outcome.orientation_error
            )
            if reason is not None:
                rejected.append(
                    {"episode_index": slot.index, "attempt": attempt, "reason": reason, **outcome.to_dict()}
                )
                _report("rejected", episode_index=slot.index, seed=seed, reason=reason)
                continue
            t0 = time.perf_counter()
            task = TASK_DESCRIPTIONS[slot.scenario]
            for frame in recording.frames:
                dataset.add_frame({**frame, "task": task})
            # Workers already run in parallel; LeRobot's per-episode encoder process pool would only compete.
            dataset.save_episode(parallel_encoding=False)
            write_s += time.perf_counter() - t0
            frames_total += outcome.steps
            kept.append({"episode_index": slot.index, "attempt": attempt, **outcome.to_dict()})
            # Written only once save_episode has returned: what this segment holds so far.
            write_json_atomic(job.partial_dir / PROGRESS, {"segment": job.segment.index, "episodes": kept})
            _report("episode", episode_index=slot.index, frames=outcome.steps)
            break
        else:
            counts = Counter(_reason_kind(r["reason"]) for r in rejected if r["episode_index"] == slot.index)
            raise QualityFilterError(
                f"Episode {slot.index} ({slot.scenario}): none of {settings.max_attempts} seeds passed the quality "
                f"filter ({settings.quality}); rejections: {dict(counts)}"
            )
    t0 = time.perf_counter()
    dataset.finalize()
    write_s += time.perf_counter() - t0
    (job.partial_dir / PROGRESS).unlink(missing_ok=True)
    record = {
        "segment": job.segment.index,
        "episodes": kept,
        "rejected": rejected,
        "frames": frames_total,
        "timing_s": {"simulate": sim_s, "write": write_s, "total": time.perf_counter() - started},
        "pid": os.getpid(),
    }
    write_json_atomic(job.partial_dir / SEGMENT_RECORD, record)
    # The commit point: a complete segment appears under its final name in one rename.
    os.replace(job.partial_dir, job.final_dir)
    return record
