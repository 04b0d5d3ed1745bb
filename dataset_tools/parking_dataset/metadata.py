"""Our metadata files next to LeRobot's in ``<root>/meta/``: what a policy needs beyond info.json.

- ``meta/action_bins.json``: the discrete control values (:mod:`gym_parking.action_bins`), so a policy rebuilds its
  tokenizer from the dataset alone;
- ``meta/parking_rig.json``: the four cameras (intrinsics at the recorded image size, camera -> ego extrinsics,
  mounting), the BEV grid and the depth target format, recorded once;
- ``meta/parking_episodes.json``: per episode its scenario, seed, outcome (final errors, steps, target slot, start
  pose), and every rejected seed with the reason;
- ``meta/parking_dataset.json``: the recorder's settings, generator version and the expert's measured figures.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from gym_parking.action_bins import ACTION_BINS_RELPATH, DEFAULT_ACTION_BINS, ActionBins
from gym_parking.features import BEV_GT_SPEC, DEPTH_MAX_M, DEPTH_STRIDE, PED_FUTURE, PED_HISTORY
from gym_parking.rig import BEV_CLASSES, CAMERA_NAMES, DEFAULT_RIG, rig_extrinsics, rig_intrinsics

from .settings import FORMAT_VERSION, RETRY_SEED_STRIDE, RecordSettings, generator_version

RIG_RELPATH = "meta/parking_rig.json"
EPISODES_RELPATH = "meta/parking_episodes.json"
DATASET_RELPATH = "meta/parking_dataset.json"
TRIM_KEY = "trimmed"
"""The key of ``meta/parking_dataset.json`` that records a ``parking-dataset trim`` (its source and radius)."""
EXTRA_META_FILES: tuple[str, ...] = (ACTION_BINS_RELPATH, RIG_RELPATH, EPISODES_RELPATH, DATASET_RELPATH)


def read_meta_json(root: Path, relpath: str, error: type[Exception] = ValueError) -> Any:
    """Our JSON file ``relpath`` of the recorded dataset at ``root``; ``error`` names a missing or corrupted one."""
    path = root / relpath
    if not path.is_file():
        raise error(f"{root} is not a recorded parking dataset: {relpath} is missing")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise error(f"{path} is corrupted ({err})") from err


def rig_metadata(image_size: tuple[int, int]) -> dict[str, Any]:
    """The camera rig, BEV grid and depth format as recorded (``meta/parking_rig.json``)."""
    h, w = image_size
    intr = rig_intrinsics(w, h)
    extr = rig_extrinsics()
    return {
        "format_version": FORMAT_VERSION,
        "frames": {
            "ego": "origin at the centre of the ego footprint on the ground; x forward, y left, z up (m)",
            "camera": "OpenCV: x right, y down, z along the optical axis",
            "extrinsics": "4x4 camera -> ego, p_ego = T @ p_cam",
        },
        "image_size": {"height": h, "width": w},
        "cameras": [
            {
                "name": cam.name,
                "feature": f"observation.images.{cam.name}",
                "position_m": list(cam.position),
                "yaw_deg": cam.yaw_deg,
                "pitch_deg": cam.pitch_deg,
                "fov_deg": cam.fov_deg,
                "intrinsics": intr[i].tolist(),
                "extrinsics": extr[i].tolist(),
            }
            for i, cam in enumerate(DEFAULT_RIG)
        ],
        "bev": {
            "feature": "observation.bev",
            "x_min": BEV_GT_SPEC.x_min,
            "x_max": BEV_GT_SPEC.x_max,
            "y_min": BEV_GT_SPEC.y_min,
            "y_max": BEV_GT_SPEC.y_max,
            "resolution_m": BEV_GT_SPEC.resolution,
            "shape": list(BEV_GT_SPEC.shape),
            "classes": list(BEV_CLASSES),
            "convention": "bev[c, i, j]: ego x in [x_min + i*res, ...), ego y in [y_min + j*res, ...)",
        },
        "depth": {
            "feature": "observation.depth",
            "stride": DEPTH_STRIDE,
            "max_m": DEPTH_MAX_M,
            "camera_order": list(CAMERA_NAMES),
            "convention": "camera-frame z of the nearest surface in each stride x stride block; 0 = nothing within max_m",
        },
        "pedestrians": {"history": PED_HISTORY, "future": PED_FUTURE, "rate_hz": 10},
    }


def expert_figures(episodes: list[dict[str, Any]], rejected: list[dict[str, Any]]) -> dict[str, Any]:
    """The expert's measured figures over every attempt of the recording (kept and rejected)."""
    attempts = episodes + rejected
    out: dict[str, Any] = {
        "attempts": len(attempts),
        "kept": len(episodes),
        "kept_rate": len(episodes) / len(attempts) if attempts else 0.0,
        "success_rate": float(np.mean([a["is_success"] for a in attempts])) if attempts else 0.0,
        "terminations": dict(Counter(str(a["termination"]) for a in attempts)),
        "rejection_reasons": dict(
            Counter(
                r["reason"] if r["reason"].startswith("termination") else r["reason"].split("=")[0]
                for r in rejected
            )
        ),
    }
    if episodes:
        pe = np.array([e["position_error"] for e in episodes])
        oe = np.array([e["orientation_error"] for e in episodes])
        steps = np.array([e["steps"] for e in episodes])
        out["kept_episodes"] = {
            "position_error_m": {"mean": float(pe.mean()), "max": float(pe.max())},
            "orientation_error_deg": {"mean": float(oe.mean()), "max": float(oe.max())},
            "frames": {"mean": float(steps.mean()), "min": int(steps.min()), "max": int(steps.max())},
            "parking_time_s": float(np.mean([e["elapsed_time"] for e in episodes])),
        }
        by_scenario: dict[str, int] = Counter(e["scenario"] for e in episodes)
        out["kept_per_scenario"] = dict(by_scenario)
    return out


def write_extra_metadata(
    root: Path,
    settings: RecordSettings,
    segment_records: list[dict[str, Any]],
    recording: dict[str, Any],
    bins: ActionBins = DEFAULT_ACTION_BINS,
) -> dict[str, Any]:
    """Write our four metadata files into the dataset at ``root``; returns the content of parking_dataset.json."""
    meta = root / "meta"
    meta.mkdir(parents=True, exist_ok=True)
    bins.save(root / ACTION_BINS_RELPATH)
    (root / RIG_RELPATH).write_text(json.dumps(rig_metadata(tuple(settings.image_size)), indent=2))
    episodes = sorted((e for r in segment_records for e in r["episodes"]), key=lambda e: e["episode_index"])
    rejected = sorted(
        (e for r in segment_records for e in r["rejected"]), key=lambda e: (e["episode_index"], e["attempt"])
    )
    (root / EPISODES_RELPATH).write_text(
        json.dumps({"format_version": FORMAT_VERSION, "episodes": episodes, "rejected": rejected}, indent=1)
    )
    info = {
        "format_version": FORMAT_VERSION,
        "generator": "parking_dataset (lerobot_parkformer)",
        "generator_version": generator_version(),
        "settings": settings.to_dict(),
        "settings_fingerprint": settings.fingerprint(),
        "seeds": {
            "base_seed": settings.seed,
            "rule": f"episode i, attempt a -> seed base_seed + i + a * {RETRY_SEED_STRIDE}",
        },
        "slot_split": settings.slot_split,
        "expert": expert_figures(episodes, rejected),
        "recording": recording,
    }
    (root / DATASET_RELPATH).write_text(json.dumps(info, indent=2))
    return info
