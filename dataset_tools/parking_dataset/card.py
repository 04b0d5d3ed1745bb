"""The dataset card (README.md): LeRobot's card template, filled with what this dataset is and how it was made."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from huggingface_hub import DatasetCard
from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata
from lerobot.datasets.utils import create_lerobot_dataset_card

from gym_parking.action_bins import ActionBins
from gym_parking.layout import START_DISTANCE
from gym_parking.pedestrians import PedestrianTraffic

from .metadata import DATASET_RELPATH, RIG_RELPATH, TRIM_KEY
from .settings import RETRY_SEED_STRIDE

TAGS = ["parking", "autonomous-driving", "parkformer", "gym_parking", "pedestrians", "imitation-learning"]
LICENSE = "apache-2.0"
PAPER = "ParkFormer: A Transformer-Based Parking Policy with Goal Embedding and Pedestrian-Aware Control (Fu et al.)"
CITATION = """@misc{fu_parkformer,
  title  = {ParkFormer: A Transformer-Based Parking Policy with Goal Embedding and Pedestrian-Aware Control},
  author = {Fu, Jun and Tian, Bin and Chen, Haonan and Meng, Shi and Yao, Tingting},
  note   = {https://github.com/little-snail-f/ParkFormer}
}"""


def _features_table(features: dict[str, dict]) -> str:
    rows = ["| feature | dtype | shape | names |", "|---|---|---|---|"]
    for key, ft in features.items():
        names = ft.get("names")
        names_s = (
            ", ".join(map(str, names)) if isinstance(names, list) else ("" if names is None else str(names))
        )
        rows.append(f"| `{key}` | {ft['dtype']} | {tuple(ft['shape'])} | {names_s} |")
    return "\n".join(rows)


def _rig_table(rig: dict[str, Any]) -> str:
    rows = [
        "| camera | position (m, ego) | yaw (deg) | pitch (deg) | FOV (deg) | fx = fy (px) |",
        "|---|---|---|---|---|---|",
    ]
    for cam in rig["cameras"]:
        pos = ", ".join(f"{v:+.2f}" for v in cam["position_m"])
        rows.append(
            f"| {cam['name']} | ({pos}) | {cam['yaw_deg']:.0f} | {cam['pitch_deg']:.0f} | {cam['fov_deg']:.0f} "
            f"| {cam['intrinsics'][0][0]:.2f} |"
        )
    return "\n".join(rows)


def _bins_text(bins: ActionBins) -> str:
    lines = []
    for name, values in zip(("throttle_brake", "steer", "reverse"), bins.axis_values(), strict=True):
        vals = ", ".join(f"{v:g}" for v in values)
        lines.append(f"- `{name}`: {len(values)} values: {vals}")
    return "\n".join(lines)


def _expert_text(expert: dict[str, Any]) -> str:
    lines = [
        f"- attempts: {expert['attempts']}, kept: {expert['kept']} ({100 * expert['kept_rate']:.1f} %), "
        f"successes among attempts: {100 * expert['success_rate']:.1f} %",
        f"- terminations of all attempts: {expert['terminations']}",
        f"- rejection reasons: {expert['rejection_reasons'] or 'none'}",
    ]
    kept = expert.get("kept_episodes")
    if kept:
        lines.append(
            f"- kept episodes: position error mean {kept['position_error_m']['mean']:.3f} m "
            f"(max {kept['position_error_m']['max']:.3f}), orientation error mean "
            f"{kept['orientation_error_deg']['mean']:.3f} deg (max {kept['orientation_error_deg']['max']:.3f}), "
            f"{kept['frames']['mean']:.1f} frames per episode ({kept['frames']['min']}-{kept['frames']['max']}), "
            f"parking time {kept['parking_time_s']:.1f} s"
        )
    return "\n".join(lines)


def _trim_text(trim: dict[str, Any]) -> str:
    """What ``parking-dataset trim`` kept of its source."""
    return (
        f" Trimmed by `parking-dataset trim` from `{trim['source']}` ({trim['source_episodes']} episodes, "
        f"{trim['source_frames']} frames): each episode from its first frame within {trim['goal_within_m']:g} m of "
        f"its goal to its end, {trim['episodes']} episodes and {trim['frames']} frames kept; the figures below "
        "describe the source's whole episodes."
    )


def _provenance_text(info: dict[str, Any]) -> str:
    """Who drove the episodes and which were kept (and, for a trimmed dataset, what the trim kept)."""
    text = _driver_text(info)
    return text + _trim_text(info[TRIM_KEY]) if TRIM_KEY in info else text


def _driver_text(info: dict[str, Any]) -> str:
    """Who drove the episodes and which were kept."""
    if "combined_from" in info:
        parts = [f"`{c['repo_id']}` ({c['episodes']} episodes)" for c in info["combined_from"]]
        return (
            "Combined by `parking-dataset combine` from " + ", ".join(parts) + "; each episode record in "
            "`meta/parking_episodes.json` names its `source`."
        )
    settings = info["settings"]
    quality = settings["quality"]
    per_scenario = info["expert"].get("kept_per_scenario", {})
    if settings.get("driver") == "dagger":
        return (
            f"Scenarios: {per_scenario}. DAgger episodes: the policy checkpoint `{settings['dagger_policy']}` drove "
            f"(the expert's own action was executed instead on a random {settings['dagger_expert_share']:.0%} of "
            "the steps"
            + (
                f", and for {settings.get('dagger_takeover_steps', 10)} steps whenever the car had stood "
                f"{settings['dagger_stall_takeover_s']} s while the expert would pull away"
                if settings.get("dagger_stall_takeover_s")
                else ""
            )
            + ") and every frame's `action` is the scripted expert's label for that observation. Every "
            "episode is kept, whatever its ending (the labels of a failed run are as valid)."
        )
    return (
        f"Scenarios: {per_scenario}. Every episode was driven by the scripted expert (hybrid A* / Reeds-Shepp "
        "planner and a tracker that yields to pedestrians) and kept only when it succeeded with a final position "
        f"error below {quality['max_position_error']} m and an orientation error below "
        f"{quality['max_orientation_error_deg']} deg (the paper's filter); rejected seeds are listed in "
        "`meta/parking_episodes.json`."
    )


def _making_text(info: dict[str, Any]) -> str:
    """The recorder's settings, seeds and the driver's figures (per source for a combined dataset)."""
    if "combined_from" in info:
        return "\n\n".join(
            f"#### Source `{c['repo_id']}`\n\n" + _provenance_text(c) + "\n\n" + _making_text(c)
            for c in info["combined_from"]
        )
    settings = info["settings"]
    seeds = info.get("seeds") or {
        "rule": f"episode i, attempt a -> seed base_seed + i + a * {RETRY_SEED_STRIDE}",
        "base_seed": settings["seed"],
    }
    lane_end = settings.get("lane_end_prob", 0.0)
    where_end = {"any": "ahead of or behind", "ahead": "ahead of", "behind": "behind"}[
        settings.get("lane_end_side", "any")
    ]
    lane_ends = (
        f"\n- street: a planter closes the parking lane right {where_end} the target slot with probability "
        f"{lane_end:g} (training-time randomisation)"
        if lane_end
        else ""
    )
    lo, hi = settings.get("start_distance", START_DISTANCE)
    side = settings.get("start_side", "any")
    if (lo, hi) != START_DISTANCE or side != "any":
        where = {
            "any": "",
            "ahead": ", the target slot ahead of the car",
            "behind": ", the car past the slot",
        }[side]
        lane_ends += f"\n- start poses: {lo:g}-{hi:g} m from the slot centre{where} (training-time option)"
    world = PedestrianTraffic()
    traffic = PedestrianTraffic(
        settings.get("min_pedestrians", world.min_count),
        settings.get("pedestrian_start_window_s", world.start_window_s),
        settings.get("pedestrian_crossing_share", world.crossing_share),
    )
    if traffic != world:
        lane_ends += (
            f"\n- pedestrians: {traffic.min_count}-{settings['max_pedestrians']} an episode, setting off "
            f"within {traffic.start_window_s:g} s, {traffic.crossing_share:.0%} crossing the ego's path "
            "(busier than the world's default; training-time option)"
        )
    opening = settings.get("expert_opening_margin")
    if opening is not None:
        lane_ends += (
            f"\n- street: the expert plans the first metres of each path with {opening:g} m clearance to parked "
            "cars and kerb where it can (a wider opening)"
        )
    yield_path = settings.get("expert_yield_path", "plan")
    if yield_path != "plan":
        lane_ends += (
            f"\n- the expert's pedestrian guard checks the `{yield_path}` path (`YieldConfig.path`; the car's own arc "
            "at its wheel angle rather than only its plan)"
        )
    slow = settings.get("expert_obstacle_slow")
    if slow is not None:
        lane_ends += (
            f"\n- the expert keeps to {slow:g} m/s where its arc comes near an obstacle away from the slot "
            "(`ExpertConfig.obstacle_slow_speed`)"
        )
    return f"""- generator: `parking-dataset record`, settings fingerprint `{info["settings_fingerprint"]}`; full
  settings in `meta/parking_dataset.json`
- target slots: split `{settings["slot_split"]}` (E2E Parking's protocol: train on even slots, evaluate on odd ones){lane_ends}
- pedestrians: up to {settings["max_pedestrians"]} per episode; seeds: {seeds["rule"]}, base seed
  {seeds["base_seed"]}

The driver's measured figures:

{_expert_text(info["expert"])}"""


def card_description(root: Path, repo_id: str, meta: LeRobotDatasetMetadata | None = None) -> str:
    """The markdown body of the card's "Dataset Description" section."""
    meta = meta or LeRobotDatasetMetadata(repo_id, root=root)
    info = json.loads((root / DATASET_RELPATH).read_text())
    rig = json.loads((root / RIG_RELPATH).read_text())
    bins = ActionBins.from_dataset_root(root)
    return f"""Demonstrations of **automated parking with moving pedestrians** in the `gym_parking` world (a pymunk 2D
world rendered by four surround perspective cameras), recorded for re-creating
ParkFormer (Fu et al., code: https://github.com/little-snail-f/ParkFormer) as a LeRobot plugin.
{meta.total_episodes} episodes, {meta.total_frames} frames at {meta.fps} Hz.
{_provenance_text(info)}

### Load it

```python
from lerobot.datasets.lerobot_dataset import LeRobotDataset
ds = LeRobotDataset("{repo_id}", video_backend="pyav")
```

or train on it: `lerobot-train --dataset.repo_id={repo_id} --dataset.video_backend=pyav --policy.type=parkformer ...`.

### Features

{_features_table(meta.features)}

`observation.state` = [speed m/s (signed), acceleration m/s^2, road-wheel steer rad, gear 0 forward / 1 reverse];
`observation.goal` = target slot centre and heading (x, y, psi) in the ego frame; `observation.pedestrians` =
per pedestrian slot, 10 past steps (oldest first) of ego-frame position, velocity, acceleration and a mask;
`observation.pedestrians_future` = the next 10 positions in the ego frame of the current step and a mask (the target
of the pedestrian-trajectory loss). `action` = [throttle_brake, steer, reverse], already snapped to the bins below.

### Camera rig (recorded once in `meta/parking_rig.json`)

Images {rig["image_size"]["height"]} x {rig["image_size"]["width"]}; ego frame x forward, y left, z up; camera frame
OpenCV. Full 3x3 intrinsics and 4x4 camera -> ego extrinsics are in the JSON file.

{_rig_table(rig)}

BEV grid (for `observation.bev` when recorded): [{rig["bev"]["x_min"]}, {rig["bev"]["x_max"]}] m x
[{rig["bev"]["y_min"]}, {rig["bev"]["y_max"]}] m at {rig["bev"]["resolution_m"]} m, classes {rig["bev"]["classes"]}.

### Discrete actions (`meta/action_bins.json`)

The expert's control is snapped to these values before it is executed and recorded, so tokenizing a recorded
action and decoding it back is exact; `ActionBins.from_dataset_root(root)` rebuilds the tokenizer's bins.

{_bins_text(bins)}

### How it was made

{_making_text(info)}
"""


def make_card(root: Path, repo_id: str) -> DatasetCard:
    """The card for the dataset at ``root`` (what ``push`` uploads, and what ``record`` writes as README.md)."""
    meta = LeRobotDatasetMetadata(repo_id, root=root)
    return create_lerobot_dataset_card(
        tags=TAGS,
        dataset_info=meta.info,
        license=LICENSE,
        repo_id=repo_id,
        dataset_description=card_description(root, repo_id, meta),
        paper=PAPER,
        url="https://github.com/little-snail-f/ParkFormer",
        citation_bibtex=CITATION,
    )


def card_kwargs(root: Path, repo_id: str) -> dict[str, Any]:
    """Keyword arguments for ``LeRobotDataset.push_to_hub`` that reproduce :func:`make_card` on the Hub."""
    return {
        "tags": TAGS,
        "license": LICENSE,
        "dataset_description": card_description(root, repo_id),
        "paper": PAPER,
        "url": "https://github.com/little-snail-f/ParkFormer",
        "citation_bibtex": CITATION,
    }


def write_card(root: Path, repo_id: str) -> Path:
    """Write README.md into the dataset root."""
    path = root / "README.md"
    make_card(root, repo_id).save(path)
    return path
