"""Record the parking dataset: plan the episodes, record segments in worker processes, merge them, add metadata.

The flow of ``parking-dataset record``:

1. plan: episode slot i (scenarios in blocks) gets seed ``base_seed + i``; slots are cut into segments;
2. record: a process pool records the segments not yet complete (:func:`worker.record_segment`), each into its own
   LeRobotDataset in ``<root>.shards/``; a progress bar counts kept episodes and frames (with ETA);
3. merge: the segments are merged in order into ``<root>`` with LeRobot's aggregation (:mod:`merge`), the action
   bins, the camera rig, the per-episode seeds and outcomes and the card are added, and the folder is moved into
   place in one rename, so ``<root>`` is either absent or a complete dataset.

An interrupted run (Ctrl-C, a killed worker, a crash) keeps its complete segments; the same command resumes it.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import queue
import shutil
import threading
import time
from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lerobot.utils.constants import HF_LEROBOT_HOME
from tqdm.auto import tqdm

from .card import write_card
from .merge import merge_segments
from .metadata import write_extra_metadata
from .settings import DEFAULT_REPO_ID, RecordSettings, default_segment_episodes, plan_slots
from .shards import Segment, ShardStore, plan_segments
from .worker import SegmentJob, init_worker, record_segment

logger = logging.getLogger(__name__)


class RecordingInterrupted(RuntimeError):
    """The recording stopped before the end; its complete segments are kept for a resume."""


def resolve_root(repo_id: str, root: str | Path | None) -> Path:
    """``root``, or LeRobot's cache location for ``repo_id`` (where ``LeRobotDataset(repo_id)`` looks offline)."""
    return Path(root).expanduser().resolve() if root is not None else HF_LEROBOT_HOME / repo_id


@dataclass
class RecordOptions:
    """Where and how to record (none of it changes the content)."""

    repo_id: str = DEFAULT_REPO_ID
    root: Path | None = None
    workers: int = 2
    """Worker processes; 0 records in this process (no pool)."""
    segment_episodes: int | None = None
    """Episodes per segment (None: :func:`settings.default_segment_episodes`)."""
    overwrite: bool = False
    keep_shards: bool = False
    progress: bool = True


@dataclass
class RecordResult:
    """What :func:`record_dataset` produced."""

    root: Path
    episodes: int
    frames: int
    wall_s: float
    record_s: float
    merge_s: float
    resumed_segments: int
    rejected: int

    @property
    def frames_per_s(self) -> float:
        return self.frames / self.wall_s if self.wall_s > 0 else 0.0


class _Progress:
    """A tqdm bar over kept episodes, fed by the workers through a queue (read by a thread of the main process)."""

    def __init__(self, total: int, done: int, frames_done: int, enabled: bool) -> None:
        self.bar = tqdm(
            total=total, initial=done, unit="ep", desc="recording", disable=not enabled, smoothing=0.1
        )
        self.frames = frames_done
        self.new_frames = 0
        self.rejected = 0
        self.started = time.perf_counter()
        self.queue: Any = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()

    def handle(self, kind: str, data: dict[str, Any]) -> None:
        if kind == "episode":
            self.frames += data["frames"]
            self.new_frames += data["frames"]
            self.bar.update(1)
        elif kind == "rejected":
            self.rejected += 1
        rate = self.new_frames / max(1e-9, time.perf_counter() - self.started)
        self.bar.set_postfix(frames=self.frames, fps=f"{rate:.0f}", rejected=self.rejected, refresh=False)

    def listen(self, q: Any) -> None:
        self.queue = q

        def run() -> None:
            while not self._stop.is_set():
                try:
                    kind, data = q.get(timeout=0.2)
                except queue.Empty:
                    continue
                except (EOFError, OSError):
                    return
                self.handle(kind, data)

        self._thread = threading.Thread(target=run, daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop listening (after draining what the workers sent) and close the bar; safe to call twice."""
        if self._thread is not None:
            time.sleep(0.3)
            self._stop.set()
            self._thread.join(timeout=2)
            self._thread = None
        self.bar.close()


class _LocalQueue:
    """The progress queue of an in-process recording (``workers=0``): calls the bar directly."""

    def __init__(self, progress: _Progress) -> None:
        self.progress = progress

    def put(self, item: tuple[str, dict[str, Any]]) -> None:
        self.progress.handle(*item)


def _check_target(root: Path, overwrite: bool) -> None:
    if root.exists() and any(root.iterdir()):
        if not overwrite:
            raise FileExistsError(
                f"{root} already holds a dataset. Pass --overwrite to replace it, or --root / --repo-id for another."
            )


def record_dataset(settings: RecordSettings, options: RecordOptions) -> RecordResult:
    """Record (or resume) the dataset described by ``settings`` and return where it is and what it holds."""
    started = time.perf_counter()
    root = resolve_root(options.repo_id, options.root)
    _check_target(root, options.overwrite)
    store = ShardStore(root)
    if options.overwrite and store.dir.exists():
        store.remove()
    slots = plan_slots(settings)
    segment_episodes = options.segment_episodes or default_segment_episodes(len(slots), options.workers)
    segments = plan_segments(slots, segment_episodes)
    manifest = store.open(settings, segment_episodes, options.repo_id)
    for dropped in store.discard_partials():
        logger.warning(
            "Discarding the unfinished %s (%d episodes saved before the interruption); it is recorded again.",
            dropped["segment"],
            dropped["saved_episodes"],
        )
    done = store.completed(segments)
    for index, record in done.items():
        if str(index) not in manifest["segments"]:
            store.record_completed(manifest, index, record)  # finished just before an interruption
    pending = [s for s in segments if s.index not in done]
    if done:
        logger.info("Resuming: %d of %d segments already recorded.", len(done), len(segments))
    progress = _Progress(
        total=len(slots),
        done=sum(len(r["episodes"]) for r in done.values()),
        frames_done=sum(r["frames"] for r in done.values()),
        enabled=options.progress,
    )
    t_record = time.perf_counter()
    try:
        records = _run_segments(pending, settings, options, store, manifest, progress)
    finally:
        progress.close()
    record_s = time.perf_counter() - t_record
    done.update(records)
    ordered = [done[s.index] for s in segments]

    t_merge = time.perf_counter()
    root.parent.mkdir(parents=True, exist_ok=True)
    staging = root.with_name(f".{root.name}.merging")
    if staging.exists():
        shutil.rmtree(staging)
    merge_segments([store.segment_dir(s) for s in segments], options.repo_id, staging)
    frames = sum(r["frames"] for r in ordered)
    rejected = sum(len(r["rejected"]) for r in ordered)
    recording = {
        "workers": options.workers,
        "segment_episodes": segment_episodes,
        "segments": len(segments),
        "frames": frames,
        "worker_timing_s": {
            k: sum(r["timing_s"][k] for r in ordered) for k in ("simulate", "write", "total")
        },
    }
    write_extra_metadata(staging, settings, ordered, recording)
    write_card(staging, options.repo_id)
    if root.exists():
        shutil.rmtree(root)  # only reached with --overwrite or an empty folder (checked above)
    staging.rename(root)
    merge_s = time.perf_counter() - t_merge
    if not options.keep_shards:
        store.remove()
    return RecordResult(
        root=root,
        episodes=len(slots),
        frames=frames,
        wall_s=time.perf_counter() - started,
        record_s=record_s,
        merge_s=merge_s,
        resumed_segments=len(segments) - len(pending),
        rejected=rejected,
    )


def _jobs(
    pending: list[Segment], settings: RecordSettings, options: RecordOptions, store: ShardStore
) -> list[SegmentJob]:
    return [
        SegmentJob(s, settings, store.partial_dir(s), store.segment_dir(s), options.repo_id) for s in pending
    ]


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Stop our own workers now (their unfinished segments stay ``.partial`` and are redone on resume)."""
    processes = list(getattr(pool, "_processes", {}).values())  # the executor has no public handle on them
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join(timeout=5)


def _run_segments(
    pending: list[Segment],
    settings: RecordSettings,
    options: RecordOptions,
    store: ShardStore,
    manifest: dict[str, Any],
    progress: _Progress,
) -> dict[int, dict[str, Any]]:
    """Record the pending segments, in this process or in a pool; returns their records by segment index."""
    records: dict[int, dict[str, Any]] = {}
    jobs = _jobs(pending, settings, options, store)
    if not jobs:
        return records
    if options.workers <= 0:
        init_worker(_LocalQueue(progress))
        try:
            for job in jobs:
                record = record_segment(job)
                records[job.segment.index] = record
                store.record_completed(manifest, job.segment.index, record)
        finally:
            init_worker(None)
        return records

    # spawn: workers must not inherit the main process's torch / OpenCV thread pools or open files.
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    progress.listen(q)
    pool = ProcessPoolExecutor(
        max_workers=min(options.workers, len(jobs)),
        mp_context=ctx,
        initializer=init_worker,
        initargs=(q, os.getpid()),
    )
    futures = {pool.submit(record_segment, job): job for job in jobs}
    try:
        remaining = set(futures)
        while remaining:
            finished, remaining = wait(remaining, return_when=FIRST_EXCEPTION)
            for fut in finished:
                job = futures[fut]
                record = fut.result()  # re-raises a worker's error here
                records[job.segment.index] = record
                store.record_completed(manifest, job.segment.index, record)
    except BrokenProcessPool as err:
        _stop_pool(pool)
        raise RecordingInterrupted(
            f"A worker process died ({err}). The {len(records)} segments finished in this run are kept in "
            f"{store.dir}; run the same command again to resume."
        ) from err
    except BaseException:
        _stop_pool(pool)
        raise
    pool.shutdown(wait=True)
    progress.close()  # drain the queue before closing it
    q.close()
    q.join_thread()
    return records
