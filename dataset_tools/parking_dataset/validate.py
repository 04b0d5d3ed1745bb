"""Check a recorded parking dataset and name what is wrong.

``validate_dataset(root)`` runs every check it can and collects problems instead of stopping at the first, so one
run names every missing feature, truncated file or inconsistent count. Checks:

- LeRobot's metadata: ``meta/info.json`` (v3.0, 10 fps), ``meta/tasks.parquet``, the episode tables, stats;
- features: every key of the feature contract (:mod:`gym_parking.features`) with its dtype, shape and names,
  exactly four cameras;
- episodes: lengths > 0 that add up to the frame count, contiguous index ranges, frame indices 0..L-1;
- data files: every parquet file readable, with the rows the episode table says it holds;
- videos: every mp4 file readable, holding as many frames as its episodes, first and last frame decodable;
- stats: present and finite for every non-string feature;
- our metadata: the action bins (and every recorded action on them), the camera rig, the per-episode records.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import av
import numpy as np
import pyarrow.parquet as pq

from gym_parking.action_bins import ACTION_BINS_RELPATH, ActionBins
from gym_parking.features import (
    ACTION,
    BEV_GT_SPEC,
    CAMERA_KEYS,
    OBS_BEV,
    OBS_DEPTH,
    OBS_IMAGE_PREFIX,
    lerobot_dataset_features,
)
from gym_parking.rig import CAMERA_NAMES

from .metadata import EPISODES_RELPATH, RIG_RELPATH
from .settings import FPS

LEROBOT_DEFAULT_KEYS = ("timestamp", "frame_index", "episode_index", "index", "task_index")
REQUIRED_STATS = ("min", "max", "mean", "std", "count")


@dataclass
class ValidationReport:
    """Problems (the dataset is not usable as recorded) and warnings (worth a look) found in a dataset."""

    root: Path
    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.errors

    def error(self, message: str) -> None:
        self.errors.append(message)

    def warn(self, message: str) -> None:
        self.warnings.append(message)

    def format(self) -> str:
        """Human-readable report."""
        lines = [f"Dataset {self.root}: {'OK' if self.ok else f'{len(self.errors)} problem(s)'}"]
        lines += [f"  {k}: {v}" for k, v in self.summary.items()]
        lines += [f"  ERROR: {e}" for e in self.errors]
        lines += [f"  warning: {w}" for w in self.warnings]
        return "\n".join(lines)


def _read_json(report: ValidationReport, root: Path, rel: str) -> Any | None:
    path = root / rel
    if not path.is_file():
        report.error(f"{rel} is missing")
        return None
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        report.error(f"{rel} is not valid JSON ({err})")
        return None


def expected_features(info_features: dict[str, dict]) -> dict[str, dict]:
    """The contract's features for the image size found in the dataset and the optional keys it recorded."""
    cameras = any(k.startswith(OBS_IMAGE_PREFIX) for k in info_features)
    cam = info_features.get(CAMERA_KEYS[0], {})
    shape = cam.get("shape") or [0, 0, 3]
    bev = info_features.get(OBS_BEV)
    return lerobot_dataset_features(
        (int(shape[0]), int(shape[1])),
        use_videos=True,
        cameras=cameras or bev is None,
        bev_shape=tuple(bev["shape"][-2:]) if bev else None,
        depth=OBS_DEPTH in info_features,
        pedestrians_future=True,
    )


def _check_features(report: ValidationReport, features: dict[str, dict]) -> dict[str, dict]:
    expected = expected_features(features)
    for key, exp in expected.items():
        got = features.get(key)
        if got is None:
            report.error(f"feature '{key}' is missing (expected {exp['dtype']} {tuple(exp['shape'])})")
            continue
        if got.get("dtype") != exp["dtype"]:
            report.error(f"feature '{key}' has dtype {got.get('dtype')!r}, expected {exp['dtype']!r}")
        if tuple(got.get("shape") or ()) != tuple(exp["shape"]):
            report.error(
                f"feature '{key}' has shape {tuple(got.get('shape') or ())}, expected {tuple(exp['shape'])}"
            )
        if got.get("names") != exp["names"]:
            report.error(f"feature '{key}' has names {got.get('names')}, expected {exp['names']}")
    for key in features:
        if key not in expected and key not in LEROBOT_DEFAULT_KEYS:
            report.warn(f"feature '{key}' is not part of the parking feature contract")
    for key in LEROBOT_DEFAULT_KEYS:
        if key not in features:
            report.error(f"LeRobot's feature '{key}' is missing")
    cams = [
        k for k, ft in features.items() if ft.get("dtype") == "video" and k.startswith("observation.images.")
    ]
    camera_free = not any(k.startswith(OBS_IMAGE_PREFIX) for k in features) and OBS_BEV in features
    if len(cams) != len(CAMERA_NAMES) and not camera_free:
        report.error(
            f"{len(cams)} camera video features ({cams}), expected {len(CAMERA_NAMES)} ({list(CAMERA_KEYS)})"
        )
    if OBS_BEV in features and tuple(features[OBS_BEV]["shape"][-2:]) != BEV_GT_SPEC.shape:
        report.warn(
            f"'{OBS_BEV}' grid {tuple(features[OBS_BEV]['shape'][-2:])} differs from the default {BEV_GT_SPEC.shape}"
        )
    return expected


def _load_episodes(report: ValidationReport, root: Path) -> list[dict[str, Any]] | None:
    files = sorted((root / "meta" / "episodes").glob("chunk-*/file-*.parquet"))
    if not files:
        report.error("meta/episodes/ holds no episode table")
        return None
    rows: list[dict[str, Any]] = []
    for path in files:
        rel = path.relative_to(root)
        try:
            table = pq.read_table(path, columns=None)
        except Exception as err:  # a truncated file raises one of several arrow errors
            report.error(f"{rel} cannot be read ({type(err).__name__}: {err})")
            return None
        keep = [c for c in table.column_names if not c.startswith("stats/")]
        rows.extend(table.select(keep).to_pylist())
    rows.sort(key=lambda r: r["episode_index"])
    return rows


def _check_episodes(report: ValidationReport, info: dict[str, Any], episodes: list[dict[str, Any]]) -> None:
    total_eps, total_frames = info.get("total_episodes"), info.get("total_frames")
    if len(episodes) != total_eps:
        report.error(
            f"meta/episodes lists {len(episodes)} episodes, info.json says total_episodes={total_eps}"
        )
    if [e["episode_index"] for e in episodes] != list(range(len(episodes))):
        report.error("episode indices in meta/episodes are not 0..N-1")
    expected_from = 0
    for e in episodes:
        ep, length = e["episode_index"], e["length"]
        if length <= 0:
            report.error(f"episode {ep} has length {length}")
        if (
            e["dataset_from_index"] != expected_from
            or e["dataset_to_index"] - e["dataset_from_index"] != length
        ):
            report.error(
                f"episode {ep}: frames [{e['dataset_from_index']}, {e['dataset_to_index']}) do not follow the previous "
                f"episode or do not match its length {length}"
            )
        expected_from = e["dataset_to_index"]
    if sum(e["length"] for e in episodes) != total_frames:
        report.error(
            f"episode lengths add up to {sum(e['length'] for e in episodes)}, info.json says {total_frames}"
        )


def _check_data(
    report: ValidationReport,
    root: Path,
    info: dict[str, Any],
    episodes: list[dict[str, Any]],
    bins: ActionBins | None,
) -> None:
    by_file: dict[tuple[int, int], list[dict[str, Any]]] = {}
    for e in episodes:
        by_file.setdefault((e["data/chunk_index"], e["data/file_index"]), []).append(e)
    data_path = info.get("data_path", "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet")
    feature_keys = [k for k, ft in info["features"].items() if ft["dtype"] not in ("video", "image")]
    off_bins = 0
    for (chunk, file), eps in sorted(by_file.items()):
        rel = data_path.format(chunk_index=chunk, file_index=file)
        path = root / rel
        if not path.is_file():
            report.error(f"{rel} is missing (episodes {[e['episode_index'] for e in eps][:5]}...)")
            continue
        try:
            table = pq.read_table(path, columns=["episode_index", "frame_index", "index", ACTION])
            schema_names = pq.read_schema(path).names
        except Exception as err:
            report.error(f"{rel} cannot be read ({type(err).__name__}: {err})")
            continue
        for key in feature_keys:
            if key not in schema_names:
                report.error(f"{rel} has no column '{key}'")
        ep_col = table.column("episode_index").to_numpy()
        fi_col = table.column("frame_index").to_numpy()
        idx_col = table.column("index").to_numpy()
        for e in eps:
            rows = np.flatnonzero(ep_col == e["episode_index"])
            if len(rows) != e["length"]:
                report.error(
                    f"{rel} holds {len(rows)} frames of episode {e['episode_index']}, expected {e['length']}"
                )
                continue
            if not np.array_equal(fi_col[rows], np.arange(e["length"])):
                report.error(
                    f"{rel}: frame_index of episode {e['episode_index']} is not 0..{e['length'] - 1}"
                )
            if not np.array_equal(idx_col[rows], np.arange(e["dataset_from_index"], e["dataset_to_index"])):
                report.error(f"{rel}: index of episode {e['episode_index']} does not match its frame range")
        if bins is not None:
            actions = np.asarray(table.column(ACTION).to_pylist(), dtype=np.float32).reshape(-1, 3)
            off_bins += int(np.sum(np.any(bins.snap(actions) != actions, axis=1)))
    if off_bins:
        report.error(f"{off_bins} recorded actions are not on the action bins of {ACTION_BINS_RELPATH}")


def _check_videos(
    report: ValidationReport,
    root: Path,
    info: dict[str, Any],
    episodes: list[dict[str, Any]],
    full_decode: bool,
) -> None:
    video_path = info.get("video_path")
    if not video_path:
        report.error("info.json has no video_path although the cameras are videos")
        return
    fps = info["fps"]
    for key in CAMERA_KEYS:
        if f"videos/{key}/chunk_index" not in (episodes[0] if episodes else {}):
            report.error(f"meta/episodes has no video columns for '{key}'")
            continue
        by_file: dict[tuple[int, int], list[dict[str, Any]]] = {}
        for e in episodes:
            by_file.setdefault((e[f"videos/{key}/chunk_index"], e[f"videos/{key}/file_index"]), []).append(e)
        for (chunk, file), eps in sorted(by_file.items()):
            rel = video_path.format(video_key=key, chunk_index=chunk, file_index=file)
            path = root / rel
            if not path.is_file():
                report.error(f"{rel} is missing")
                continue
            end_s = max(e[f"videos/{key}/to_timestamp"] for e in eps)
            expected_frames = int(round(end_s * fps))
            try:
                frames, first, last = _probe_video(path, full_decode)
            except Exception as err:  # PyAV raises InvalidDataError & co. for damaged files
                report.error(f"{rel} cannot be decoded ({type(err).__name__}: {err})")
                continue
            if frames < expected_frames:
                report.error(f"{rel} decodes to {frames} frames, its episodes need {expected_frames}")
            h, w = info["features"][key]["shape"][:2]
            for name, img in (("first", first), ("last", last)):
                if img is None or img.shape != (h, w, 3):
                    report.error(
                        f"{rel}: {name} frame has shape {None if img is None else img.shape}, expected {(h, w, 3)}"
                    )


def _probe_video(path: Path, full_decode: bool = False) -> tuple[int, np.ndarray | None, np.ndarray | None]:
    """Frame count (packets, or decoded frames with ``full_decode``), first and last frame of an mp4.

    Demuxing every packet reads the whole file (a truncated file comes up short or raises) at about 130,000 packets/s;
    decoding everything costs about 40 times more, so by default only the first frame and the last keyframe
    interval are decoded.
    """
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        if full_decode:
            count, first, last = 0, None, None
            for frame in container.decode(stream):
                first = frame.to_ndarray(format="rgb24") if first is None else first
                last = frame
                count += 1
            return count, first, None if last is None else last.to_ndarray(format="rgb24")
        pts = [p.pts for p in container.demux(stream) if p.size > 0]
        first = next((f.to_ndarray(format="rgb24") for f in _decode_from(container, stream, None)), None)
        last = None
        if pts:
            for frame in _decode_from(container, stream, max(pts)):
                last = frame
            last = None if last is None else last.to_ndarray(format="rgb24")
        return len(pts), first, last


def _decode_from(
    container: av.container.InputContainer, stream: av.video.stream.VideoStream, pts: int | None
):
    """Decoded frames from the keyframe at or before ``pts`` (None: from the start) to the end."""
    container.seek(0 if pts is None else pts, stream=stream, backward=True, any_frame=False)
    yield from container.decode(stream)


def _check_stats(report: ValidationReport, root: Path, features: dict[str, dict]) -> None:
    stats = _read_json(report, root, "meta/stats.json")
    if stats is None:
        return
    for key, ft in features.items():
        if ft["dtype"] in ("string", "language"):
            continue
        st = stats.get(key)
        if st is None:
            report.error(f"meta/stats.json has no stats for '{key}'")
            continue
        for name in REQUIRED_STATS:
            if name not in st:
                report.error(f"meta/stats.json: '{key}' lacks '{name}'")
                continue
            values = np.asarray(st[name], dtype=np.float64)
            if not np.all(np.isfinite(values)):
                report.error(f"meta/stats.json: '{key}' {name} is not finite")


def _check_extra_meta(report: ValidationReport, root: Path, info: dict[str, Any]) -> ActionBins | None:
    bins = None
    if not (root / ACTION_BINS_RELPATH).is_file():
        report.error(f"{ACTION_BINS_RELPATH} is missing (a policy cannot rebuild its tokenizer)")
    else:
        try:
            bins = ActionBins.load(root / ACTION_BINS_RELPATH)
        except (ValueError, KeyError, TypeError, json.JSONDecodeError) as err:
            report.error(f"{ACTION_BINS_RELPATH} is not valid ({err})")
    rig = _read_json(report, root, RIG_RELPATH)
    if rig is not None:
        cams = rig.get("cameras", [])
        if [c.get("name") for c in cams] != list(CAMERA_NAMES):
            report.error(
                f"{RIG_RELPATH} describes cameras {[c.get('name') for c in cams]}, expected {list(CAMERA_NAMES)}"
            )
        for c in cams:
            if np.asarray(c.get("intrinsics")).shape != (3, 3) or np.asarray(c.get("extrinsics")).shape != (
                4,
                4,
            ):
                report.error(
                    f"{RIG_RELPATH}: camera '{c.get('name')}' lacks a 3x3 intrinsics or 4x4 extrinsics matrix"
                )
        h, w = info["features"].get(CAMERA_KEYS[0], {}).get("shape", [0, 0])[:2]
        if CAMERA_KEYS[0] in info["features"] and rig.get("image_size") != {"height": h, "width": w}:
            report.error(f"{RIG_RELPATH} is for images {rig.get('image_size')}, the videos are {h} x {w}")
    eps = _read_json(report, root, EPISODES_RELPATH)
    if eps is not None and len(eps.get("episodes", [])) != info.get("total_episodes"):
        report.error(
            f"{EPISODES_RELPATH} describes {len(eps.get('episodes', []))} episodes, the dataset has {info.get('total_episodes')}"
        )
    return bins


def validate_dataset(
    root: str | Path, check_videos: bool = True, full_decode: bool = False
) -> ValidationReport:
    """Run every check on the dataset at ``root`` (see the module docstring); ``full_decode`` decodes every video frame."""
    root = Path(root)
    report = ValidationReport(root=root)
    if not root.is_dir():
        report.error(f"{root} does not exist")
        return report
    info = _read_json(report, root, "meta/info.json")
    if info is None:
        return report
    if info.get("codebase_version") != "v3.0":
        report.error(f"codebase_version is {info.get('codebase_version')!r}, expected 'v3.0'")
    if info.get("fps") != FPS:
        report.error(f"fps is {info.get('fps')}, expected {FPS}")
    features = info.get("features", {})
    _check_features(report, features)
    if not (root / "meta" / "tasks.parquet").is_file():
        report.error("meta/tasks.parquet is missing")
    bins = _check_extra_meta(report, root, info)
    _check_stats(report, root, features)
    episodes = _load_episodes(report, root)
    if episodes is not None:
        _check_episodes(report, info, episodes)
        if ACTION in features:
            _check_data(report, root, info, episodes, bins)
        if check_videos and all(k in features for k in CAMERA_KEYS):
            _check_videos(report, root, info, episodes, full_decode)
        lengths = [e["length"] for e in episodes]
        report.summary.update(
            episodes=len(episodes),
            frames=int(sum(lengths)),
            length_min_mean_max=(min(lengths), round(float(np.mean(lengths)), 1), max(lengths))
            if lengths
            else None,
            tasks=sorted({t for e in episodes for t in (e.get("tasks") or [])}),
        )
    report.summary["cameras"] = sum(1 for k in CAMERA_KEYS if k in features)
    report.summary["duration_s"] = (
        round(report.summary.get("frames", 0) / info["fps"], 1) if info.get("fps") else math.nan
    )
    return report
