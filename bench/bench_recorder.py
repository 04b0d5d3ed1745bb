"""Benchmark the dataset recorder against LeRobot's writer alone, on the same frames, in the same run.

    .venv/bin/python bench/bench_recorder.py                 # 12 episodes, 2 workers
    .venv/bin/python bench/bench_recorder.py --episodes 16 --repeat 3

1. recorder: ``parking-dataset record`` end to end (worker start-up, simulation, rendering, expert, LeRobot's
   writer in the workers, merge, metadata) into a temporary folder; frames/s = kept frames / wall time;
2. simulation alone: the same episodes (same seeds) driven again in this process, cameras rendered, nothing written;
3. LeRobot's writer alone: those frames, held in memory, written in one process with ``LeRobotDataset.create`` /
   ``add_frame`` / ``save_episode`` (LeRobot's defaults, parallel encoding on) / ``finalize``.

With ``--repeat`` the medians are printed.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("SVT_LOG", "1")

from lerobot.datasets.lerobot_dataset import LeRobotDataset  # noqa: E402

from gym_parking.env import TASK_DESCRIPTIONS  # noqa: E402
from parking_dataset.drivers import driver_for  # noqa: E402
from parking_dataset.episode import make_env, rollout  # noqa: E402
from parking_dataset.record import RecordOptions, record_dataset  # noqa: E402
from parking_dataset.settings import FPS, ROBOT_TYPE, RecordSettings  # noqa: E402
from parking_dataset.worker import dataset_features, quiet_libraries  # noqa: E402


def bench_recorder(settings: RecordSettings, workers: int, out: Path) -> tuple[float, int, Path, dict]:
    """Run the recorder end to end; returns (frames/s, frames, dataset root, timings)."""
    root = out / "recorded"
    t0 = time.perf_counter()
    result = record_dataset(
        settings, RecordOptions(repo_id="bench/parking", root=root, workers=workers, progress=False)
    )
    wall = time.perf_counter() - t0
    return (
        result.frames / wall,
        result.frames,
        root,
        {"wall_s": wall, "record_s": result.record_s, "merge_s": result.merge_s},
    )


def simulate(settings: RecordSettings, root: Path) -> tuple[list[tuple[str, list[dict]]], float, int]:
    """Drive the recorded episodes again (same seeds) and keep their frames; returns (episodes, seconds, frames)."""
    records = json.loads((root / "meta" / "parking_episodes.json").read_text())["episodes"]
    driver = driver_for(settings)
    envs = {}
    episodes = []
    t0 = time.perf_counter()
    for rec in records:
        env = envs.get(rec["scenario"]) or envs.setdefault(
            rec["scenario"], make_env(rec["scenario"], settings)
        )
        frames = rollout(env, driver, rec["seed"], settings).frames
        if len(frames) != rec["steps"]:
            # The expert's planner also stops on a wall-clock limit, so under load it may take another path.
            print(
                f"note: seed {rec['seed']} gave {len(frames)} frames now, {rec['steps']} when recorded",
                flush=True,
            )
        episodes.append((rec["scenario"], frames))
    return episodes, time.perf_counter() - t0, sum(len(f) for _, f in episodes)


def bench_writer(settings: RecordSettings, episodes: list[tuple[str, list[dict]]], out: Path) -> float:
    """LeRobot's writer alone on in-memory frames, one process, LeRobot's defaults; returns frames/s."""
    root = out / "writer_only"
    t0 = time.perf_counter()
    ds = LeRobotDataset.create(
        repo_id="bench/writer_only",
        fps=FPS,
        features=dataset_features(settings),
        root=root,
        robot_type=ROBOT_TYPE,
        use_videos=True,
        video_backend="pyav",
    )
    n = 0
    for scenario, frames in episodes:
        task = TASK_DESCRIPTIONS[scenario]
        for frame in frames:
            ds.add_frame({**frame, "task": task})
        ds.save_episode()
        n += len(frames)
    ds.finalize()
    return n / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--episodes", type=int, default=12)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--keep", type=Path, default=None, help="keep the outputs in this folder")
    args = p.parse_args(argv)
    quiet_libraries()
    settings = RecordSettings(episodes=args.episodes, seed=args.seed)
    rec_fps, writer_fps, sim_fps = [], [], []
    for r in range(args.repeat):
        out = Path(tempfile.mkdtemp(prefix="bench_recorder_")) if args.keep is None else args.keep / f"run{r}"
        try:
            fps, frames, root, timing = bench_recorder(settings, args.workers, out)
            episodes, sim_s, sim_frames = simulate(settings, root)
            quiet_libraries()  # loading LeRobot metadata turns the datasets progress bars back on
            wfps = bench_writer(settings, episodes, out)
        finally:
            if args.keep is None:
                shutil.rmtree(out, ignore_errors=True)
        rec_fps.append(fps)
        writer_fps.append(wfps)
        sim_fps.append(sim_frames / sim_s)
        print(
            f"run {r}: {frames} frames ({args.episodes} episodes) | recorder end to end ({args.workers} workers): "
            f"{fps:.1f} frames/s [wall {timing['wall_s']:.1f} s = record {timing['record_s']:.1f} s + merge "
            f"{timing['merge_s']:.1f} s + start] | simulation+render+expert alone (1 process): {sim_frames / sim_s:.1f} "
            f"frames/s | LeRobot writer alone (1 process): {wfps:.1f} frames/s | ratio recorder/writer {fps / wfps:.2f}",
            flush=True,
        )
    med = statistics.median
    print(
        f"median of {args.repeat}: recorder {med(rec_fps):.1f} frames/s, LeRobot writer alone {med(writer_fps):.1f} "
        f"frames/s, ratio {med(rec_fps) / med(writer_fps):.2f}; simulation alone {med(sim_fps):.1f} frames/s "
        f"(cpus: {os.cpu_count()}, load average {os.getloadavg()[0]:.1f})"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
