"""``parking-dataset trim``: each episode kept from its first frame near the goal, frames copied unchanged."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from lerobot.datasets.lerobot_dataset import LeRobotDataset  # noqa: E402

from gym_parking.features import ACTION, OBS_BEV, OBS_GOAL, OBS_PEDESTRIANS, OBS_STATE  # noqa: E402
from parking_dataset.cli import main as dataset_cli  # noqa: E402
from parking_dataset.combine import combine_datasets  # noqa: E402
from parking_dataset.record import RecordOptions, record_dataset  # noqa: E402
from parking_dataset.settings import QualityFilter, RecordSettings  # noqa: E402
from parking_dataset.trim import TrimError, first_frame_within, trim_dataset  # noqa: E402
from parking_dataset.validate import validate_dataset  # noqa: E402

KEEP_ALL = QualityFilter(max_position_error=1e9, max_orientation_error_deg=1e9, require_success=False)
COPIED = (OBS_STATE, OBS_GOAL, OBS_PEDESTRIANS, OBS_BEV, ACTION)


@pytest.fixture(scope="module")
def source(tmp_path_factory) -> Path:
    """Three short BEV episodes (no cameras) in which the creeping car's distance to the goal changes."""
    root = tmp_path_factory.mktemp("trim") / "src"
    settings = RecordSettings(
        episodes=3,
        max_steps=14,
        bev=True,
        cameras=False,
        driver="test_dataset_drivers:Creep",
        quality=KEEP_ALL,
        seed=7,
    )
    record_dataset(settings, RecordOptions(repo_id="test/src", root=root, workers=0, progress=False))
    return root


def _goal_distances(ds: LeRobotDataset, ep: int) -> np.ndarray:
    lo, hi = int(ds.meta.episodes["dataset_from_index"][ep]), int(ds.meta.episodes["dataset_to_index"][ep])
    goal = np.stack([ds[i][OBS_GOAL].numpy() for i in range(lo, hi)])
    return np.hypot(goal[:, 0], goal[:, 1])


def test_first_frame_within() -> None:
    goal = np.array([[5.0, 0.0, 0.0], [3.0, 4.0, 0.0], [2.0, 0.0, 1.0], [6.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    assert first_frame_within(goal, 5.0) == 0
    assert first_frame_within(goal, 4.9) == 2  # frame 1 is at exactly 5 m
    assert first_frame_within(goal, 0.5) is None
    with pytest.raises(ValueError, match=r"\(T, 3\)"):
        first_frame_within(np.zeros(3), 1.0)


def test_trim_keeps_each_tail_unchanged(source: Path, tmp_path: Path) -> None:
    src = LeRobotDataset("test/src", root=source)
    dists = [_goal_distances(src, ep) for ep in range(src.meta.total_episodes)]
    # A radius that cuts an episode's head: the distance at the latest frame that is closer than every frame
    # before it (the creeping car closes in on some slots for a few steps).
    cuts = [(k, ep) for ep, d in enumerate(dists) for k in range(1, len(d) - 1) if d[k] < d[:k].min()]
    assert cuts, "the fixture must give a trim that cuts frames"
    radius = float(dists[max(cuts)[1]][max(cuts)[0]])
    starts = [int(np.flatnonzero(d <= radius)[0]) if (d <= radius).any() else None for d in dists]
    assert max(s for s in starts if s is not None) > 0
    kept = [ep for ep, s in enumerate(starts) if s is not None and len(dists[ep]) - s >= 2]

    out = trim_dataset(("test/src", source), "test/trimmed", tmp_path / "trimmed", radius)
    assert validate_dataset(out).ok
    ds = LeRobotDataset("test/trimmed", root=out)
    assert ds.meta.total_episodes == len(kept)
    assert len(ds) == sum(len(dists[ep]) - starts[ep] for ep in kept)
    for new_ep, ep in enumerate(kept):
        lo = int(ds.meta.episodes["dataset_from_index"][new_ep])
        src_lo = int(src.meta.episodes["dataset_from_index"][ep]) + starts[ep]
        for t in range(len(dists[ep]) - starts[ep]):
            a, b = ds[lo + t], src[src_lo + t]
            assert int(a["frame_index"]) == t  # the tail restarts at frame 0
            for key in COPIED:
                assert np.array_equal(a[key].numpy(), b[key].numpy()), (key, ep, t)
    eps = json.loads((out / "meta" / "parking_episodes.json").read_text())
    assert [e["source_episode_index"] for e in eps["episodes"]] == kept
    assert [e["source_frames"][0] for e in eps["episodes"]] == [starts[ep] for ep in kept]
    info = json.loads((out / "meta" / "parking_dataset.json").read_text())
    assert info["trimmed"]["goal_within_m"] == radius and info["trimmed"]["frames"] == len(ds)
    assert info["settings"]["driver"] == "test_dataset_drivers:Creep"  # the source's provenance is kept
    assert "Trimmed by `parking-dataset trim`" in (out / "README.md").read_text()
    assert (out / "meta" / "action_bins.json").read_text() == (
        source / "meta" / "action_bins.json"
    ).read_text()

    # A trimmed dataset combines with others, and the combined card still says what was trimmed.
    both = combine_datasets([("test/src", source), ("test/trimmed", out)], "test/both", tmp_path / "both")
    assert validate_dataset(both).ok
    assert "Trimmed by `parking-dataset trim`" in (both / "README.md").read_text()


def test_trim_with_a_wide_radius_copies_everything(source: Path, tmp_path: Path) -> None:
    out = trim_dataset(("test/src", source), "test/all", tmp_path / "all", 1e3)
    src, ds = LeRobotDataset("test/src", root=source), LeRobotDataset("test/all", root=out)
    assert ds.meta.total_episodes == src.meta.total_episodes and len(ds) == len(src)
    for i in (0, len(src) // 2, len(src) - 1):
        for key in COPIED:
            assert np.array_equal(ds[i][key].numpy(), src[i][key].numpy())
    # The statistics are LeRobot's own, recomputed from the same frames.
    assert np.allclose(ds.meta.stats[ACTION]["mean"], src.meta.stats[ACTION]["mean"])


def test_trim_refuses_bad_input(source: Path, tmp_path: Path, capsys) -> None:
    with pytest.raises(TrimError, match="no episode"):
        trim_dataset(("test/src", source), "test/none", tmp_path / "none", 1e-3)
    assert not (tmp_path / "none").exists() and not (tmp_path / ".none.trimming").exists()
    with pytest.raises(TrimError, match="positive"):
        trim_dataset(("test/src", source), "test/x", tmp_path / "x", float("nan"))
    with pytest.raises(TrimError, match="is the source"):
        trim_dataset(("test/src", source), "test/x", source, 3.0)
    (tmp_path / "exists").mkdir()
    with pytest.raises(FileExistsError, match="--overwrite"):
        trim_dataset(("test/src", source), "test/x", tmp_path / "exists", 3.0)
    with pytest.raises(TrimError, match="parking_rig.json"):
        trim_dataset(("test/x", tmp_path / "exists"), "test/x", tmp_path / "y", 3.0)
    # The CLI names the problem and exits non-zero.
    code = dataset_cli(
        [
            "trim",
            "--root",
            str(tmp_path / "z"),
            "--repo-id",
            "t/z",
            "--source",
            str(source),
            "--goal-within-m",
            "0",
        ]
    )
    assert code != 0 and "positive" in capsys.readouterr().err


def test_trim_refuses_video_datasets(tmp_path: Path) -> None:
    root = tmp_path / "cams"
    settings = RecordSettings(
        episodes=1, max_steps=3, image_size=(32, 32), driver="test_dataset_drivers:Creep", quality=KEEP_ALL
    )
    record_dataset(settings, RecordOptions(repo_id="test/cams", root=root, workers=0, progress=False))
    with pytest.raises(TrimError, match="without videos only"):
        trim_dataset(("test/cams", root), "test/x", tmp_path / "x", 1e3)
