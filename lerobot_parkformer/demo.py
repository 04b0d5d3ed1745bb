"""The main job's demo: the embedded ParkFormer checkpoint and the expert in both scenarios, videos and a table.

    parking-demo [--output-dir outputs/demo] [--checkpoint DIR | --embedded NAME] [--limit N]
    parking-demo --expert-only [--seed 0] [--episodes 1]

By default it runs the closed-loop benchmark's quick protocol (48 held-out runs a scenario, docs/benchmark.md) for
two rows, the scripted expert and the checkpoint that ships inside the package
(``lerobot_parkformer/pretrained/``, trained on the project's own CPU recipe), writes one evaluation video per row
and scenario (top view with the predicted controls, the BEV with the goal cross-attention and the predicted
pedestrian trajectories) plus ``table.md`` / ``table.json`` / per-slot plots / the training curve, and prints the
table. ``--embedded NAME`` picks another embedded checkpoint by name (for example ``parkformer_bev_stack_cpu``,
the network under the project's test-time rules). ``--expert-only`` drives single expert episodes instead (no
policy). No download and no account are needed.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from gym_parking.demo import expert_episodes

from .pretrained import available_checkpoints, embedded_checkpoint


def benchmark_args(output_dir: Path, checkpoint: Path, limit: int | None = None) -> list[str]:
    """The benchmark command line the demo runs: quick protocol, expert + the checkpoint, one video each."""
    args = ["--rows", "expert", "--policy", f"parkformer={checkpoint}", "--quick", "--videos", "1"]
    args += ["--output-dir", str(output_dir), "--fresh", "--train-dir", f"parkformer={checkpoint}"]
    if limit is not None:
        args += ["--limit", str(limit)]
    return args


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--output-dir", type=Path, default=Path("outputs/demo"))
    parser.add_argument(
        "--checkpoint", type=Path, default=None, help="a pretrained_model dir (default: the embedded one)"
    )
    parser.add_argument(
        "--embedded",
        default=None,
        metavar="NAME",
        help=f"an embedded checkpoint by name (default: the default one); one of {available_checkpoints()}",
    )
    parser.add_argument(
        "--limit", type=int, default=None, help="only the first N runs a scenario (smoke test)"
    )
    parser.add_argument("--expert-only", action="store_true", help="single expert episodes, no policy")
    parser.add_argument("--seed", type=int, default=0, help="--expert-only: first seed")
    parser.add_argument("--episodes", type=int, default=1, help="--expert-only: episodes per scenario")
    args = parser.parse_args(argv)
    if args.checkpoint is not None and args.embedded is not None:
        parser.error("--checkpoint and --embedded name the checkpoint twice; give one of them")
    if args.expert_only:
        expert_episodes(args.output_dir, args.seed, args.episodes)
        return
    from .benchmark.cli import main as benchmark_main

    if args.checkpoint is not None:
        checkpoint = args.checkpoint
    elif args.embedded is not None:
        checkpoint = embedded_checkpoint(args.embedded)
    else:
        checkpoint = embedded_checkpoint()
    cmd = benchmark_args(args.output_dir, checkpoint, args.limit)
    print("parking-benchmark " + " ".join(cmd), flush=True)
    benchmark_main(cmd)
    print((args.output_dir / "table.md").read_text())


if __name__ == "__main__":
    main()
