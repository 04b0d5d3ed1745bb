"""The shard folder of a recording in progress: its segments and its manifest.

Layout, next to the dataset root ``<root>``::

    <root>.shards/
        manifest.json             settings + fingerprint + one entry per completed segment (main process only)
        segment-0000/             a finalized LeRobotDataset holding episodes [0, S) of the final dataset
        segment-0001.partial/     a segment being written (or left by a killed worker); never merged
            progress.json         the episodes of this segment saved so far (written after each save_episode)

A segment becomes complete in one atomic step: its LeRobotDataset is finalized inside ``*.partial``, its episode
records are written next to it (``parking_segment.json``), and only then is the folder renamed. A half-written
episode therefore never reaches a merged dataset: LeRobot's parquet writer keeps its file footer until
``finalize()``, so a segment cut short cannot be reopened and is recorded again from its slots' seeds.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .settings import EpisodeSlot, RecordSettings

MANIFEST = "manifest.json"
SEGMENT_RECORD = "parking_segment.json"
PROGRESS = "progress.json"
PARTIAL_SUFFIX = ".partial"


def write_json_atomic(path: Path, data: Any) -> None:
    """Write JSON so that a reader (or a crash) never sees a half-written file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=2)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def shards_dir_for(root: Path) -> Path:
    """The shard folder of the dataset at ``root``."""
    return root.with_name(root.name + ".shards")


@dataclass(frozen=True)
class Segment:
    """A run of consecutive episode slots recorded into one LeRobotDataset by one worker."""

    index: int
    slots: tuple[EpisodeSlot, ...]

    @property
    def name(self) -> str:
        return f"segment-{self.index:04d}"


def plan_segments(slots: list[EpisodeSlot], segment_episodes: int) -> list[Segment]:
    """Cut the slots, in dataset order, into segments of ``segment_episodes``."""
    if segment_episodes < 1:
        raise ValueError(f"segment_episodes must be >= 1, got {segment_episodes}")
    return [
        Segment(i, tuple(slots[start : start + segment_episodes]))
        for i, start in enumerate(range(0, len(slots), segment_episodes))
    ]


class ShardStore:
    """Read and write the shard folder of one recording."""

    def __init__(self, root: Path) -> None:
        self.dir = shards_dir_for(root)

    def segment_dir(self, segment: Segment) -> Path:
        return self.dir / segment.name

    def partial_dir(self, segment: Segment) -> Path:
        return self.dir / (segment.name + PARTIAL_SUFFIX)

    @property
    def manifest_path(self) -> Path:
        return self.dir / MANIFEST

    def load_manifest(self) -> dict[str, Any] | None:
        if not self.manifest_path.is_file():
            return None
        return json.loads(self.manifest_path.read_text())

    def open(self, settings: RecordSettings, segment_episodes: int, repo_id: str) -> dict[str, Any]:
        """Start or resume: check that existing shards were made with the same settings, or create the manifest.

        Raises:
            ValueError: the shard folder belongs to a recording with other settings.
        """
        manifest = self.load_manifest()
        expected = {
            "fingerprint": settings.fingerprint(),
            "segment_episodes": segment_episodes,
            "repo_id": repo_id,
        }
        if manifest is not None:
            for key, value in expected.items():
                if manifest.get(key) != value:
                    raise ValueError(
                        f"{self.dir} holds an interrupted recording made with other settings ({key}: "
                        f"{manifest.get(key)!r} there, {value!r} now). Rerun with the same options to resume it, "
                        "or pass --overwrite to discard it."
                    )
            return manifest
        manifest = {**expected, "settings": settings.to_dict(), "segments": {}}
        write_json_atomic(self.manifest_path, manifest)
        return manifest

    def completed(self, segments: list[Segment]) -> dict[int, dict[str, Any]]:
        """Records of the segments already complete on disk (a renamed segment folder is the proof)."""
        done: dict[int, dict[str, Any]] = {}
        for segment in segments:
            record = self.segment_dir(segment) / SEGMENT_RECORD
            if record.is_file():
                done[segment.index] = json.loads(record.read_text())
        return done

    def discard_partials(self) -> list[dict[str, Any]]:
        """Remove the folders of segments that were being written; returns what each had saved (for the log)."""
        dropped = []
        if not self.dir.is_dir():
            return dropped
        for path in sorted(self.dir.glob(f"segment-*{PARTIAL_SUFFIX}")):
            progress = path / PROGRESS
            saved = json.loads(progress.read_text()).get("episodes", []) if progress.is_file() else []
            dropped.append({"segment": path.name, "saved_episodes": len(saved)})
            shutil.rmtree(path)
        return dropped

    def record_completed(self, manifest: dict[str, Any], index: int, record: dict[str, Any]) -> None:
        """Add a completed segment to the manifest (main process only, so there is one writer)."""
        manifest["segments"][str(index)] = {
            "episodes": [e["episode_index"] for e in record["episodes"]],
            "frames": record["frames"],
            "rejected": len(record["rejected"]),
        }
        write_json_atomic(self.manifest_path, manifest)

    def remove(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)
