"""Expert demo episodes: drive both scenarios with the scripted expert, film them, print the metrics.

    python -m gym_parking.demo [--output-dir outputs/demo] [--seed 0] [--episodes 1]

This is ``parking-demo --expert-only`` (the main job, ``lerobot_parkformer.demo``, evaluates the embedded policy
checkpoint beside the expert).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import gymnasium as gym
import numpy as np

from . import GYM_IDS


def run_episode(scenario: str, seed: int, video_path: Path | None) -> dict:
    """Drive one expert episode; return its metrics (and write its video when ``video_path`` is given)."""
    from lerobot.utils.io_utils import write_video

    from .action_bins import ActionBins
    from .expert import ParkingExpert

    env = gym.make(GYM_IDS[scenario], render_mode="rgb_array", render_cameras_in_view=True)
    obs, info = env.reset(seed=seed)
    expert = ParkingExpert(snap=ActionBins())
    expert.reset(env.unwrapped)
    frames = [env.render()] if video_path else []
    steps = 0
    while True:
        obs, reward, terminated, truncated, info = env.step(expert.act(obs))
        steps += 1
        if video_path:
            frames.append(env.render())
        if terminated or truncated:
            break
    env.close()
    if video_path:
        video_path.parent.mkdir(parents=True, exist_ok=True)
        write_video(str(video_path), frames, fps=env.metadata["render_fps"])
    return {
        "scenario": scenario,
        "seed": seed,
        "success": bool(info["is_success"]),
        "collision": bool(info["is_collision"]),
        "termination": info["termination"],
        "position_error_m": round(float(info["position_error"]), 4),
        "orientation_error_deg": round(float(info["orientation_error"]), 4),
        "time_s": round(float(info["elapsed_time"]), 2),
        "steps": steps,
        "target_slot": int(info["target_slot"]),
        "video": str(video_path) if video_path else None,
    }


def expert_episodes(output_dir: Path, seed: int, episodes: int) -> None:
    """``--expert-only``: single expert episodes per scenario, the first one filmed, metrics to ``metrics.json``."""
    records = []
    for scenario in GYM_IDS:
        for k in range(episodes):
            video = output_dir / f"{scenario}_seed{seed + k}.mp4" if k == 0 else None
            rec = run_episode(scenario, seed + k, video)
            records.append(rec)
            print(
                f"{scenario:13s} seed={rec['seed']:<4d} {rec['termination']:10s} PE={rec['position_error_m']:.3f} m "
                f"OE={rec['orientation_error_deg']:.3f} deg  t={rec['time_s']:.1f} s"
                + (f"  video={rec['video']}" if rec["video"] else "")
            )
    sr = 100.0 * np.mean([r["success"] for r in records])
    cr = 100.0 * np.mean([r["collision"] for r in records])
    print(f"episodes={len(records)} SR={sr:.1f} % CR={cr:.1f} %")
    output_dir.mkdir(parents=True, exist_ok=True)
    (output_dir / "metrics.json").write_text(json.dumps(records, indent=2))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--output-dir", type=Path, default=Path("outputs/demo"))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=1, help="episodes per scenario (videos of the first)")
    args = parser.parse_args(argv)
    expert_episodes(args.output_dir, args.seed, args.episodes)


if __name__ == "__main__":
    main()
