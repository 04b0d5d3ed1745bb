"""Merge finalized segment datasets into one LeRobotDataset with LeRobot's aggregation.

This follows ``lerobot.datasets.aggregate.aggregate_datasets`` step by step and calls LeRobot's own functions for
the metadata checks, the video concatenation, the episode metadata and the final stats, with one exception: the
frame data. LeRobot 0.6.1's ``aggregate_data`` round-trips the parquet files through pandas, and
``pyarrow.Table.from_pandas`` cannot rebuild a fixed-shape array column of two or more dimensions (our
``observation.pedestrians`` is (4, 10, 7)): it fails with ``ArrowTypeError: Did not pass numpy.dtype object``.
:class:`_DataAppender` does the same job (re-index ``index``, ``episode_index`` and ``task_index``, one row group
per episode, rotate files at the size limit) on arrow tables, which keep the column types, and it appends to an
open file instead of rewriting the destination for every source.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
from lerobot.datasets.aggregate import (
    aggregate_metadata,
    aggregate_videos,
    finalize_aggregation,
    merge_video_feature_info_for_aggregate,
    validate_all_metadata,
)
from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata
from lerobot.datasets.io_utils import get_file_size_in_mb
from lerobot.datasets.utils import (
    DEFAULT_CHUNK_SIZE,
    DEFAULT_DATA_FILE_SIZE_IN_MB,
    DEFAULT_DATA_PATH,
    DEFAULT_VIDEO_FILE_SIZE_IN_MB,
    update_chunk_file_indices,
)

logger = logging.getLogger(__name__)


class _DataAppender:
    """Appends the data files of source datasets to the destination's, keeping arrow column types."""

    def __init__(self, root: Path, max_mb: float, chunk_size: int) -> None:
        self.root = root
        self.max_mb = max_mb
        self.chunk_size = chunk_size
        self.chunk, self.file = 0, 0
        self.current_mb = 0.0
        self.writer: pq.ParquetWriter | None = None
        self.schema: pa.Schema | None = None

    def _path(self) -> Path:
        return self.root / DEFAULT_DATA_PATH.format(chunk_index=self.chunk, file_index=self.file)

    def _rotate(self) -> None:
        self.close()
        self.chunk, self.file = update_chunk_file_indices(self.chunk, self.file, self.chunk_size)
        self.current_mb = 0.0

    def append(self, src: LeRobotDatasetMetadata, dst: LeRobotDatasetMetadata) -> dict:
        """Copy every data file of ``src``; returns LeRobot's ``data_idx`` (with ``src_to_dst``) for the metadata."""
        # Map the source's task indices to the destination's unified task table.
        task_map = np.array(
            [dst.tasks.loc[name, "task_index"] for name in src.tasks.sort_values("task_index").index],
            dtype=np.int64,
        )
        files = sorted(
            set(zip(src.episodes["data/chunk_index"], src.episodes["data/file_index"], strict=True))
        )
        src_to_dst = {}
        for chunk, file in files:
            path = src.root / DEFAULT_DATA_PATH.format(chunk_index=chunk, file_index=file)
            size_mb = get_file_size_in_mb(path)
            if self.writer is not None and self.current_mb + size_mb >= self.max_mb:
                self._rotate()
            table = pq.read_table(path)
            table = self._reindex(table, dst.info.total_episodes, dst.info.total_frames, task_map)
            if self.writer is None:
                out = self._path()
                out.parent.mkdir(parents=True, exist_ok=True)
                self.schema = self.schema or table.schema
                self.writer = pq.ParquetWriter(out, self.schema, compression="snappy", use_dictionary=True)
            table = table.cast(self.schema)
            # One row group per episode, like LeRobot's writer, so episode reads touch one group.
            episodes = table.column("episode_index").to_numpy()
            starts = np.concatenate(([0], np.flatnonzero(np.diff(episodes)) + 1, [len(episodes)]))
            for a, b in zip(starts[:-1], starts[1:], strict=True):
                self.writer.write_table(table.slice(a, b - a))
            self.current_mb += size_mb
            src_to_dst[(chunk, file)] = (self.chunk, self.file)
        return {"chunk": self.chunk, "file": self.file, "src_to_dst": src_to_dst}

    @staticmethod
    def _reindex(table: pa.Table, episode_offset: int, frame_offset: int, task_map: np.ndarray) -> pa.Table:
        def replace(t: pa.Table, name: str, values: pa.Array) -> pa.Table:
            i = t.schema.get_field_index(name)
            return t.set_column(i, t.schema.field(i), values.cast(t.schema.field(i).type))

        table = replace(table, "episode_index", pc.add(table.column("episode_index"), episode_offset))
        table = replace(table, "index", pc.add(table.column("index"), frame_offset))
        tasks = task_map[table.column("task_index").to_numpy()]
        return replace(table, "task_index", pa.array(tasks))

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
            self.writer = None


def merge_segments(
    segment_roots: list[Path],
    repo_id: str,
    out_root: Path,
    data_files_size_in_mb: float = DEFAULT_DATA_FILE_SIZE_IN_MB,
    video_files_size_in_mb: float = DEFAULT_VIDEO_FILE_SIZE_IN_MB,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
) -> None:
    """Merge the LeRobotDatasets at ``segment_roots`` (in that episode order) into a new dataset at ``out_root``."""
    if not segment_roots:
        raise ValueError("No segments to merge")
    all_metadata = [LeRobotDatasetMetadata(f"{repo_id}-{p.name}", root=p) for p in segment_roots]
    fps, robot_type, _ = validate_all_metadata(all_metadata)
    features = merge_video_feature_info_for_aggregate(all_metadata)
    video_keys = [key for key, ft in features.items() if ft["dtype"] == "video"]
    dst = LeRobotDatasetMetadata.create(
        repo_id=repo_id,
        fps=fps,
        robot_type=robot_type,
        features=features,
        root=out_root,
        use_videos=bool(video_keys),
        chunks_size=chunk_size,
        data_files_size_in_mb=data_files_size_in_mb,
        video_files_size_in_mb=video_files_size_in_mb,
    )
    unique_tasks = pd.concat([m.tasks for m in all_metadata]).index.unique()
    dst.tasks = pd.DataFrame(
        {"task_index": range(len(unique_tasks))}, index=pd.Index(unique_tasks, name="task")
    )
    dst.episodes = {}
    meta_idx = {"chunk": 0, "file": 0}
    videos_idx = {
        key: {"chunk": 0, "file": 0, "latest_duration": 0, "episode_duration": 0} for key in video_keys
    }
    appender = _DataAppender(out_root, data_files_size_in_mb, chunk_size)
    try:
        for src in all_metadata:
            videos_idx = aggregate_videos(src, dst, videos_idx, video_files_size_in_mb, chunk_size)
            data_idx = appender.append(src, dst)
            meta_idx = aggregate_metadata(src, dst, meta_idx, data_idx, videos_idx)
            dst.info.total_episodes += src.total_episodes
            dst.info.total_frames += src.total_frames
    finally:
        appender.close()
    finalize_aggregation(dst, all_metadata)
