"""``parking-dataset``: record, validate, publish and describe the parking expert dataset.

parking-dataset record                      # the paper-size dataset into $HF_LEROBOT_HOME/<repo_id>
parking-dataset record --episodes 8 --root /tmp/parking
parking-dataset validate [--repo-id ID | --root DIR]
parking-dataset push [--repo-id ID | --root DIR] [--private]
parking-dataset info [--repo-id ID | --root DIR]
parking-dataset combine --repo-id OUT --sources A B ...
parking-dataset trim --repo-id OUT --source SRC --goal-within-m 3
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from gym_parking.expert.controller import YIELD_PATHS
from gym_parking.layout import LANE_END_SIDES, START_SIDES, check_start_options

from .settings import DEFAULT_REPO_ID, PAPER_EPISODES, SCENARIOS, QualityFilter, RecordSettings

EXIT_INVALID = 1
EXIT_USAGE = 2
EXIT_PUBLISH = 3
EXIT_INTERRUPTED = 4


def _add_location(p: argparse.ArgumentParser) -> None:
    p.add_argument("--repo-id", default=DEFAULT_REPO_ID, help=f"dataset id (default {DEFAULT_REPO_ID})")
    p.add_argument(
        "--root",
        type=Path,
        default=None,
        help="dataset folder (default: LeRobot's cache, $HF_LEROBOT_HOME/<repo-id>, where lerobot-train finds it)",
    )


def _image_size(text: str) -> tuple[int, int]:
    parts = text.lower().replace("x", ",").split(",")
    if len(parts) == 1:
        return int(parts[0]), int(parts[0])
    if len(parts) == 2:
        return int(parts[0]), int(parts[1])
    raise argparse.ArgumentTypeError(f"image size must be N or HxW, got {text!r}")


def _distance_range(text: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"a distance range must be LOW,HIGH in metres, got {text!r}"
        ) from None
    try:
        return check_start_options((lo, hi), "any")
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _scenarios(text: str) -> tuple[str, ...]:
    names = tuple(s.strip() for s in text.split(",") if s.strip())
    for s in names:
        if s not in SCENARIOS:
            raise argparse.ArgumentTypeError(f"unknown scenario {s!r}; choose from {', '.join(SCENARIOS)}")
    return names


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="parking-dataset", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    rec = sub.add_parser("record", help="record expert episodes into a LeRobotDataset v3.0")
    _add_location(rec)
    rec.add_argument(
        "--episodes",
        type=int,
        default=PAPER_EPISODES,
        help=f"total episodes, split across scenarios (default {PAPER_EPISODES}, the paper's)",
    )
    rec.add_argument(
        "--scenarios",
        type=_scenarios,
        default=SCENARIOS,
        help="comma-separated (default: perpendicular,parallel)",
    )
    rec.add_argument(
        "--workers", type=int, default=2, help="worker processes (default 2; 0 = record in this process)"
    )
    rec.add_argument(
        "--seed", type=int, default=0, help="base seed: episode i gets seed SEED + i (default 0)"
    )
    rec.add_argument(
        "--max-pedestrians",
        type=int,
        default=RecordSettings.max_pedestrians,
        help="pedestrians per episode at most (default 4)",
    )
    rec.add_argument(
        "--min-pedestrians",
        type=int,
        default=RecordSettings.min_pedestrians,
        help="pedestrians per episode at least (default 0; with the two options below a training-time option for "
        "recording more encounters with walkers)",
    )
    rec.add_argument(
        "--pedestrian-start-window",
        type=float,
        default=RecordSettings.pedestrian_start_window_s,
        metavar="SECONDS",
        help="pedestrians set off within this many seconds of the start (default 12)",
    )
    rec.add_argument(
        "--pedestrian-crossing-share",
        type=float,
        default=RecordSettings.pedestrian_crossing_share,
        help="share of pedestrians that cross the lane between the start and the slot (default 0.6)",
    )
    rec.add_argument(
        "--image-size",
        type=_image_size,
        default=RecordSettings.image_size,
        help="camera size N or HxW (default 128)",
    )
    rec.add_argument(
        "--depth",
        action="store_true",
        help="also record observation.depth (per-camera depth at 1/8 resolution)",
    )
    rec.add_argument(
        "--bev", action="store_true", help="also record observation.bev (ground-truth BEV masks, 64 x 64)"
    )
    rec.add_argument(
        "--no-cameras",
        action="store_true",
        help="leave the cameras out (needs --bev): a fast camera-free dataset for perception=bev_gt",
    )
    rec.add_argument(
        "--action-noise",
        type=float,
        default=RecordSettings.action_noise,
        help="DART exploration: std of the correlated noise added to the executed (not the recorded) control, "
        "in units of full pedal / lock (default 0: none)",
    )
    rec.add_argument(
        "--slot-split",
        choices=("train", "eval", "all"),
        default="train",
        help="target slots (default train: even slots)",
    )
    rec.add_argument(
        "--lane-end-prob",
        type=float,
        default=0.0,
        help="street only: probability that a planter closes the parking lane right ahead of or behind the target "
        "slot (a training-time randomisation; default 0, the protocol's fixed street)",
    )
    rec.add_argument(
        "--lane-end-side",
        choices=LANE_END_SIDES,
        default=RecordSettings.lane_end_side,
        help="with --lane-end-prob: which end the planter closes (default any: a fair coin; ahead: from the "
        "target's front edge on, the geometry of the street's held-out slot 5)",
    )
    rec.add_argument(
        "--start-distance",
        type=_distance_range,
        default=RecordSettings.start_distance,
        metavar="LOW,HIGH",
        help="range of the start pose's distance to the slot centre, m (default 4,10: the world's band; a "
        "training-time option for oversampling one kind of start)",
    )
    rec.add_argument(
        "--start-side",
        choices=START_SIDES,
        default=RecordSettings.start_side,
        help="where the target slot lies along the start heading: ahead (the car drives towards it), behind (it "
        "has driven past it) or any (default: the world's mixture, lot 50/50, street 30 %% ahead)",
    )
    rec.add_argument(
        "--expert-opening-margin",
        type=float,
        default=None,
        metavar="M",
        help="street: the expert plans each path's first 4 m with a hard clearance of M metres to parked cars and "
        "kerb first, then as usual (a wider opening; gym_parking.expert.with_opening_margin). Default: off",
    )
    rec.add_argument(
        "--expert-yield-path",
        default=RecordSettings.expert_yield_path,
        choices=YIELD_PATHS,
        help="whose swept path the expert's pedestrian guard checks, driving or labelling: plan (its planned path; "
        "default), arc (the car's own arc at its wheel angle in the gear it asks for: waits that follow what a "
        "policy sees), or plan_or_arc",
    )
    rec.add_argument(
        "--expert-obstacle-slow",
        type=float,
        default=None,
        metavar="V",
        help="the expert driver keeps to V m/s where its outline swept 2 m along its arc comes within 0.3 m of an "
        "obstacle, away from the slot (ExpertConfig.obstacle_slow_speed; the policy's obstacle_slow_speed rule "
        "as labels). Default: off",
    )
    rec.add_argument(
        "--max-steps",
        type=int,
        default=None,
        help="cut episodes after this many steps (default: the env's 30 s timeout)",
    )
    rec.add_argument(
        "--max-attempts",
        type=int,
        default=RecordSettings.max_attempts,
        help="seeds tried per episode before giving up",
    )
    rec.add_argument(
        "--max-position-error",
        type=float,
        default=QualityFilter.max_position_error,
        help="quality filter, m (default 0.5)",
    )
    rec.add_argument(
        "--max-orientation-error",
        type=float,
        default=QualityFilter.max_orientation_error_deg,
        help="quality filter, deg (default 0.5)",
    )
    rec.add_argument(
        "--no-require-success",
        action="store_true",
        help="keep episodes that did not end in success (debugging only; the error limits still apply)",
    )
    rec.add_argument(
        "--segment-episodes",
        type=int,
        default=None,
        help="episodes per resumable segment (default: about 4 per worker, <= 40)",
    )
    rec.add_argument(
        "--dagger",
        metavar="CHECKPOINT",
        default=None,
        help="DAgger: this policy checkpoint (a pretrained_model folder) drives and the expert labels every frame; "
        "every episode is kept (the labels of a failed run are as valid), so the quality filter is off",
    )
    rec.add_argument(
        "--dagger-expert-share",
        type=float,
        default=0.0,
        help="with --dagger: probability per step that the expert's label is executed instead (default 0)",
    )
    rec.add_argument(
        "--dagger-stall-takeover",
        type=float,
        default=None,
        metavar="SECONDS",
        help="with --dagger: once the car has stood this long while the expert would pull away, the expert drives "
        "for --dagger-takeover-steps (records the policy's stalls with the pull-away labels; default off)",
    )
    rec.add_argument(
        "--dagger-takeover-steps", type=int, default=10, help="length of a stall takeover, steps"
    )
    rec.add_argument(
        "--dagger-replan-moving",
        action="store_true",
        help="with --dagger: when the car leaves the expert's path, the labels re-plan from where it is on the move "
        "instead of braking to a standstill first (default off: the labels of the DAgger sets of sessions 11-24)",
    )
    rec.add_argument("--driver", default="expert", help=argparse.SUPPRESS)  # 'module:callable', for tests
    rec.add_argument(
        "--overwrite", action="store_true", help="replace an existing dataset and discard interrupted shards"
    )
    rec.add_argument("--keep-shards", action="store_true", help="keep the per-segment datasets after merging")
    rec.add_argument("--push-to-hub", action="store_true", help="publish the dataset after recording")
    rec.add_argument("--private", action="store_true", help="with --push-to-hub: create a private repository")
    rec.add_argument("--no-progress", action="store_true", help="no progress bar")

    val = sub.add_parser("validate", help="check a dataset; exits non-zero and names every problem")
    _add_location(val)
    val.add_argument("--no-videos", action="store_true", help="skip the video checks")
    val.add_argument("--full-decode", action="store_true", help="decode every video frame (slower)")
    val.add_argument("--json", action="store_true", help="print the report as JSON")

    push = sub.add_parser("push", help="publish an existing local dataset with LeRobot's push_to_hub")
    _add_location(push)
    push.add_argument("--private", action="store_true")
    push.add_argument("--branch", default=None)
    push.add_argument("--no-validate", action="store_true", help="publish without validating first")

    comb = sub.add_parser(
        "combine",
        help="write several recorded datasets as one (e.g. expert demonstrations + DAgger episodes) for training",
    )
    _add_location(comb)
    comb.add_argument(
        "--sources",
        nargs="+",
        required=True,
        help="source datasets in episode order: repo ids in LeRobot's cache or dataset folders; a source named k "
        "times is written k times (its frames sampled k times as often in training)",
    )
    comb.add_argument("--overwrite", action="store_true", help="replace an existing output dataset")

    trim = sub.add_parser(
        "trim",
        help="copy a dataset keeping each episode from its first frame near the goal (no-video datasets only)",
    )
    _add_location(trim)
    trim.add_argument(
        "--source", required=True, help="source dataset: a repo id in LeRobot's cache or a folder"
    )
    trim.add_argument(
        "--goal-within-m",
        type=float,
        required=True,
        help="keep each episode from its first frame with the slot centre within this distance (m) of the ego",
    )
    trim.add_argument("--overwrite", action="store_true", help="replace an existing output dataset")

    info = sub.add_parser(
        "info", help="print what a dataset holds (episodes, frames, seeds, the expert's figures)"
    )
    _add_location(info)
    return parser


def _root(args: argparse.Namespace) -> Path:
    from .record import resolve_root

    return resolve_root(args.repo_id, args.root)


def _cmd_record(args: argparse.Namespace) -> int:
    from .drivers import ExpertUnavailableError, driver_for
    from .publish import PublishError, check_can_publish, push_dataset
    from .record import RecordingInterrupted, RecordOptions, record_dataset
    from .validate import validate_dataset
    from .worker import QualityFilterError

    settings = RecordSettings(
        episodes=args.episodes,
        scenarios=args.scenarios,
        seed=args.seed,
        image_size=args.image_size,
        max_pedestrians=args.max_pedestrians,
        slot_split=args.slot_split,
        depth=args.depth,
        bev=args.bev,
        cameras=not args.no_cameras,
        action_noise=args.action_noise,
        max_steps=args.max_steps,
        max_attempts=args.max_attempts,
        quality=(
            QualityFilter(math.inf, math.inf, False)
            if args.dagger
            else QualityFilter(
                args.max_position_error, args.max_orientation_error, not args.no_require_success
            )
        ),
        driver="dagger" if args.dagger else args.driver,
        dagger_policy=str(Path(args.dagger).resolve()) if args.dagger else None,
        dagger_expert_share=args.dagger_expert_share,
        dagger_stall_takeover_s=args.dagger_stall_takeover,
        dagger_takeover_steps=args.dagger_takeover_steps,
        dagger_replan_moving=args.dagger_replan_moving,
        lane_end_prob=args.lane_end_prob,
        lane_end_side=args.lane_end_side,
        start_distance=args.start_distance,
        start_side=args.start_side,
        expert_opening_margin=args.expert_opening_margin,
        expert_yield_path=args.expert_yield_path,
        expert_obstacle_slow=args.expert_obstacle_slow,
        min_pedestrians=args.min_pedestrians,
        pedestrian_start_window_s=args.pedestrian_start_window,
        pedestrian_crossing_share=args.pedestrian_crossing_share,
    )
    if args.push_to_hub:
        try:
            check_can_publish()  # say so now rather than after the recording
        except PublishError as err:
            print(f"error: --push-to-hub cannot work: {err}", file=sys.stderr)
            return EXIT_PUBLISH
    try:
        driver_for(settings)  # fail before starting workers when the expert is missing
    except (ExpertUnavailableError, FileNotFoundError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_USAGE
    options = RecordOptions(
        repo_id=args.repo_id,
        root=args.root,
        workers=args.workers,
        segment_episodes=args.segment_episodes,
        overwrite=args.overwrite,
        keep_shards=args.keep_shards,
        progress=not args.no_progress,
    )
    try:
        result = record_dataset(settings, options)
    except FileExistsError as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except QualityFilterError as err:
        print(f"error: {err}. The segments recorded so far are kept; rerun to resume.", file=sys.stderr)
        return EXIT_INVALID
    except RecordingInterrupted as err:
        print(f"\nrecording interrupted: {err}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except KeyboardInterrupt:
        print("\nrecording interrupted (Ctrl-C). Rerun the same command to resume.", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(
        f"Recorded {result.episodes} episodes, {result.frames} frames into {result.root} in {result.wall_s:.1f} s "
        f"({result.frames_per_s:.1f} frames/s end to end; recording {result.record_s:.1f} s, merge {result.merge_s:.1f} s; "
        f"{result.rejected} seeds rejected; {result.resumed_segments} segments resumed)"
    )
    report = validate_dataset(result.root)
    print(report.format())
    if not report.ok:
        return EXIT_INVALID
    if args.push_to_hub:
        try:
            url = push_dataset(args.repo_id, result.root, private=args.private, validate=False)
        except PublishError as err:
            print(f"error: {err}", file=sys.stderr)
            return EXIT_PUBLISH
        print(f"Published {url}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from .validate import validate_dataset

    report = validate_dataset(_root(args), check_videos=not args.no_videos, full_decode=args.full_decode)
    if args.json:
        print(
            json.dumps(
                {
                    "root": str(report.root),
                    "ok": report.ok,
                    "errors": report.errors,
                    "warnings": report.warnings,
                    "summary": report.summary,
                },
                indent=2,
                default=str,
            )
        )
    else:
        print(report.format())
    return 0 if report.ok else EXIT_INVALID


def _cmd_push(args: argparse.Namespace) -> int:
    from .publish import PublishError, push_dataset

    try:
        url = push_dataset(
            args.repo_id, _root(args), private=args.private, branch=args.branch, validate=not args.no_validate
        )
    except PublishError as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_PUBLISH
    print(f"Published {url}")
    return 0


def _cmd_combine(args: argparse.Namespace) -> int:
    from .combine import CombineError, combine_datasets
    from .validate import validate_dataset

    sources = [_source(src) for src in args.sources]
    try:
        root = combine_datasets(sources, args.repo_id, _root(args), overwrite=args.overwrite)
    except (CombineError, FileExistsError) as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_USAGE
    report = validate_dataset(root)
    print(f"Combined {len(sources)} datasets into {root}")
    print(report.format())
    return 0 if report.ok else EXIT_INVALID


def _source(text: str) -> tuple[str, Path]:
    """A source dataset named on the command line: a folder, or a repo id in LeRobot's cache."""
    from .record import resolve_root

    path = Path(text).expanduser()
    return (path.name, path.resolve()) if path.is_dir() else (text, resolve_root(text, None))


def _cmd_trim(args: argparse.Namespace) -> int:
    from .metadata import DATASET_RELPATH, TRIM_KEY
    from .trim import TrimError, trim_dataset
    from .validate import validate_dataset

    try:
        root = trim_dataset(
            _source(args.source), args.repo_id, _root(args), args.goal_within_m, args.overwrite
        )
    except (TrimError, FileExistsError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_USAGE
    trim = json.loads((root / DATASET_RELPATH).read_text())[TRIM_KEY]
    print(
        f"Trimmed {trim['source']} ({trim['source_episodes']} episodes, {trim['source_frames']} frames) into {root}: "
        f"{trim['episodes']} episodes, {trim['frames']} frames within {trim['goal_within_m']:g} m of the goal onwards"
    )
    report = validate_dataset(root)
    print(report.format())
    return 0 if report.ok else EXIT_INVALID


def _cmd_info(args: argparse.Namespace) -> int:
    from .metadata import DATASET_RELPATH

    root = _root(args)
    info_path, ours = root / "meta" / "info.json", root / DATASET_RELPATH
    if not info_path.is_file():
        print(f"error: no dataset at {root}", file=sys.stderr)
        return EXIT_INVALID
    info = json.loads(info_path.read_text())
    print(f"{root}: {info['total_episodes']} episodes, {info['total_frames']} frames at {info['fps']} Hz")
    print("features:", ", ".join(f"{k} {tuple(v['shape'])}" for k, v in info["features"].items()))
    if ours.is_file():
        data = json.loads(ours.read_text())
        for src in data.get("combined_from", []):
            print(f"combined from {src['repo_id']}: {src['episodes']} episodes ({src['root']})")
        if "combined_from" in data:
            return 0
        print(
            f"generator {data['generator_version']}, seeds: {data['seeds']['rule']} (base {data['seeds']['base_seed']})"
        )
        print("expert:", json.dumps(data["expert"], indent=1))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``parking-dataset`` console script."""
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    from .worker import quiet_libraries

    os.environ.setdefault("SVT_LOG", "1")
    quiet_libraries()
    commands = {
        "record": _cmd_record,
        "validate": _cmd_validate,
        "push": _cmd_push,
        "combine": _cmd_combine,
        "trim": _cmd_trim,
        "info": _cmd_info,
    }
    return commands[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
