"""A recording killed mid-episode resumes without a partial episode, into LeRobot's cache, readable offline."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).parent
REPO_ID = "test/parking_resume"
RECORD = [
    sys.executable, "-m", "parking_dataset.cli", "record", "--repo-id", REPO_ID, "--episodes", "3", "--seed", "7",
    "--max-steps", "12", "--driver", "test_dataset_drivers:CrashingCreep", "--no-require-success",
    "--max-position-error", "1e9", "--max-orientation-error", "1e9", "--segment-episodes", "1", "--keep-shards",
    "--no-progress",
]  # fmt: skip


def _env(home: Path, **extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PARKING_TEST_CRASH_AFTER_ACTS"}
    env.update(HF_LEROBOT_HOME=str(home), HF_HUB_OFFLINE="1", PYTHONPATH=str(TESTS), **extra)
    return env


def test_killed_recording_resumes_without_partial_episode(tmp_path: Path) -> None:
    home = tmp_path / "lerobot_home"
    root = home / REPO_ID
    shards = root.with_name(root.name + ".shards")
    # Episode 0 takes 12 actions; the 18th kills the process in the middle of episode 1.
    crashed = subprocess.run(
        [*RECORD, "--workers", "0"],
        env=_env(home, PARKING_TEST_CRASH_AFTER_ACTS="18"),
        capture_output=True,
        text=True,
    )
    assert crashed.returncode == 17, crashed.stderr[-2000:]
    assert not root.exists()  # nothing half-made at the dataset's place
    assert (shards / "segment-0000" / "parking_segment.json").is_file()
    partial = shards / "segment-0001.partial"
    assert partial.is_dir() and not (partial / "parking_segment.json").exists()
    (shards / "segment-0000" / "kept-marker").write_text("segment 0 must not be recorded again")

    resumed = subprocess.run([*RECORD, "--workers", "2"], env=_env(home), capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    assert "1 segments resumed" in resumed.stdout and "Dataset" in resumed.stdout and "OK" in resumed.stdout
    assert (shards / "segment-0000" / "kept-marker").is_file()
    assert not list(shards.glob("*.partial"))
    episodes = json.loads((root / "meta" / "parking_episodes.json").read_text())["episodes"]
    assert [(e["seed"], e["steps"]) for e in episodes] == [(7, 12), (8, 12), (9, 12)]

    # The cache default: LeRobot finds it by repo id alone, offline, exactly as after a Hub download.
    load = (
        "from lerobot.datasets.lerobot_dataset import LeRobotDataset\n"
        f"ds = LeRobotDataset({REPO_ID!r}, video_backend='pyav')\n"
        "assert ds.num_episodes == 3 and ds.num_frames == 36, (ds.num_episodes, ds.num_frames)\n"
        "assert [int(ds[i]['frame_index']) for i in (11, 12)] == [11, 0]\n"
        "print('loaded', ds.root)\n"
    )
    out = subprocess.run([sys.executable, "-c", load], env=_env(home), capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    assert str(root) in out.stdout
