"""Roll out one driven episode in the parking env and turn it into LeRobot frames.

The whole episode is kept in memory (about 35 MB for a 30 s episode of four 128 x 128 cameras) before anything is
handed to LeRobot's writer, for two reasons: the quality filter can only judge an episode at its end (an episode is
all or nothing), and ``observation.pedestrians_future`` needs the pedestrians' true future.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Protocol

import numpy as np

from gym_parking.action_bins import DEFAULT_ACTION_BINS, ActionBins
from gym_parking.env import ParkingEnv
from gym_parking.features import (
    ACTION,
    BEV_GT_SPEC,
    CAMERA_KEYS,
    DEPTH_MAX_M,
    DEPTH_STRIDE,
    OBS_BEV,
    OBS_DEPTH,
    OBS_GOAL,
    OBS_PEDESTRIANS,
    OBS_PEDESTRIANS_FUTURE,
    OBS_STATE,
    PED_FUTURE,
    pack_bev,
)
from gym_parking.rig import CAMERA_NAMES

from .settings import NOISE_CORRELATION, RecordSettings


class Driver(Protocol):
    """What drives the car: the expert, or a scripted driver in tests."""

    def reset(self, env: ParkingEnv) -> None:
        """Prepare for the episode the env was just reset to."""

    def act(self, obs: dict[str, Any]) -> np.ndarray:
        """The (3,) control for this observation (what the frame records as its ``action``).

        A driver may also have ``seed_episode(seed)`` (called before ``reset`` with the episode seed, for its own
        random draws) and ``executed_action()`` (the control the env executes instead of the recorded one, e.g.
        DAgger's policy action while the recorded one is the expert's label).
        """


def make_env(scenario: str, settings: RecordSettings) -> ParkingEnv:
    """The env a recording uses (cameras unless camera-free; depth and BEV rasters only when recorded)."""
    if settings.bev and not (
        BEV_GT_SPEC.x_min == -BEV_GT_SPEC.x_max == BEV_GT_SPEC.y_min == -BEV_GT_SPEC.y_max
    ):
        raise ValueError(f"The recorded BEV grid must be centred on the ego car, got {BEV_GT_SPEC}")
    if settings.depth and (settings.image_size[0] % DEPTH_STRIDE or settings.image_size[1] % DEPTH_STRIDE):
        raise ValueError(
            f"--depth needs an image size divisible by {DEPTH_STRIDE}, got {settings.image_size}"
        )
    return ParkingEnv(
        scenario=scenario,
        render_mode=None,
        image_size=tuple(settings.image_size),
        use_cameras=settings.cameras,
        depth=settings.depth,
        bev=settings.bev,
        bev_range=BEV_GT_SPEC.x_max,
        bev_resolution=BEV_GT_SPEC.resolution,
        max_pedestrians=settings.max_pedestrians,
        slot_split=settings.slot_split,
        layout_kwargs={
            "par_lane_end_prob": settings.lane_end_prob,
            "par_lane_end_side": settings.lane_end_side,
        },
        start_distance=settings.start_distance,
        start_side=settings.start_side,
        pedestrian_traffic=settings.pedestrian_traffic(),
    )


@dataclass
class EpisodeOutcome:
    """How an episode ended (the per-episode record kept in ``meta/parking_episodes.json``)."""

    scenario: str
    seed: int
    steps: int
    termination: str | None
    is_success: bool
    position_error: float
    orientation_error: float
    longitudinal_error: float
    lateral_error: float
    elapsed_time: float
    target_slot: int
    start_pose: list[float]
    final_pose: list[float]
    collided_with: list[str]
    max_pedestrians_seen: int
    driver_stats: dict[str, float]
    """What the driver reports about itself (the expert: planning and acting time, re-plans, pedestrian holds)."""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class EpisodeRecording:
    """The frames of one episode (feature key -> array, no ``task``) and its outcome."""

    frames: list[dict[str, np.ndarray]]
    outcome: EpisodeOutcome


def downsample_depth(
    depth: np.ndarray, stride: int = DEPTH_STRIDE, max_depth: float = DEPTH_MAX_M
) -> np.ndarray:
    """(C, H, W) metric z-depth -> (C, H/stride, W/stride): nearest surface per block, 0 where none within range."""
    c, h, w = depth.shape
    blocks = depth.reshape(c, h // stride, stride, w // stride, stride).min(axis=(2, 4))
    return np.where(blocks <= max_depth, blocks, 0.0).astype(np.float32)


def pedestrian_future(
    current_xy: np.ndarray, current_mask: np.ndarray, ego_poses: np.ndarray, horizon: int = PED_FUTURE
) -> np.ndarray:
    """Future pedestrian positions of every frame, in the ego frame of that frame.

    Args:
        current_xy: (S, K, 2) each observation's current pedestrian positions in that observation's ego frame
            (the last history row of ``pedestrians``); S = frames + 1 (the observation after the last action too).
        current_mask: (S, K) 1 where the pedestrian slot is occupied.
        ego_poses: (S, 3) world (x, y, yaw) of the ego car at each observation.
        horizon: F future steps.

    Returns:
        (S - 1, K, F, 3) float32: x, y at t+1 ... t+F in the ego frame at t, and a mask (0 past the episode's end).
    """
    s_count, k_count = current_mask.shape
    frames = s_count - 1
    cos, sin = np.cos(ego_poses[:, 2]), np.sin(ego_poses[:, 2])
    # Ego frame of observation s -> world.
    wx = ego_poses[:, None, 0] + cos[:, None] * current_xy[..., 0] - sin[:, None] * current_xy[..., 1]
    wy = ego_poses[:, None, 1] + sin[:, None] * current_xy[..., 0] + cos[:, None] * current_xy[..., 1]
    t = np.arange(frames)
    idx = t[:, None] + np.arange(1, horizon + 1)[None, :]  # (T, F)
    valid = idx <= frames
    idx = np.minimum(idx, frames)
    fx = wx[idx] - ego_poses[t, 0][:, None, None]  # (T, F, K)
    fy = wy[idx] - ego_poses[t, 1][:, None, None]
    c, s = cos[t][:, None, None], sin[t][:, None, None]
    ex = c * fx + s * fy
    ey = -s * fx + c * fy
    mask = current_mask[idx] * valid[..., None]
    out = np.stack([ex, ey, mask], axis=-1) * mask[..., None]  # zero rows where absent
    return out.transpose(0, 2, 1, 3).astype(np.float32)  # (T, K, F, 3)


DRIVER_STATS = {
    "plan_time": "plan_time_s",
    "act_time": "act_time_s",
    "replans": "replans",
    "holds": "holds",
    "takeovers": "stall_takeovers",
}
"""Attributes of the expert read after an episode, and their names in the episode record."""


def driver_stats(driver: Driver) -> dict[str, float]:
    """The driver's own per-episode figures, where it exposes them (scripted test drivers need not)."""
    return {
        name: float(getattr(driver, attr)) for attr, name in DRIVER_STATS.items() if hasattr(driver, attr)
    }


def _pose(env: ParkingEnv) -> np.ndarray:
    return np.array([env.ego.x, env.ego.y, env.ego.yaw], dtype=np.float64)


def rollout(
    env: ParkingEnv,
    driver: Driver,
    seed: int,
    settings: RecordSettings,
    bins: ActionBins = DEFAULT_ACTION_BINS,
) -> EpisodeRecording:
    """Drive one episode from ``env.reset(seed=seed)`` to its end and collect its frames.

    The driver's control is snapped to the action bins, that snapped control is what the env executes, and it is
    what the frame records, so a recorded action tokenizes and decodes back exactly.
    """
    obs, info = env.reset(seed=seed)
    if hasattr(driver, "seed_episode"):
        driver.seed_episode(seed)
    driver.reset(env)
    executed_of = getattr(driver, "executed_action", None)
    # The noise has its own generator seeded by the episode seed: the same seed gives the same episode.
    noise_rng = np.random.default_rng([int(seed), 0x5EED])
    noise = np.zeros(2)
    innovation = settings.action_noise * math.sqrt(1.0 - NOISE_CORRELATION**2)
    start_pose = _pose(env)
    frames: list[dict[str, np.ndarray]] = []
    ped_xy, ped_mask, poses = [], [], []
    peak_peds = 0
    info_end = info
    done = False
    while True:
        # Every observation's current pedestrians and ego pose, the one after the last action included: the
        # future targets of the last frames come from them.
        peds = obs["pedestrians"]
        ped_xy.append(peds[:, -1, :2].astype(np.float64))
        ped_mask.append(peds[:, -1, 6].astype(np.float64))
        poses.append(_pose(env))
        peak_peds = max(peak_peds, int(peds[:, -1, 6].sum()))
        if done or (settings.max_steps is not None and len(frames) >= settings.max_steps):
            break
        action = bins.snap(np.asarray(driver.act(obs), dtype=np.float64)).astype(np.float32)
        frame = (
            {key: obs["pixels"][name] for key, name in zip(CAMERA_KEYS, CAMERA_NAMES, strict=True)}
            if settings.cameras
            else {}
        )
        frame[OBS_STATE] = obs["agent_pos"]
        frame[OBS_GOAL] = obs["goal"]
        frame[OBS_PEDESTRIANS] = peds
        if settings.depth:
            frame[OBS_DEPTH] = downsample_depth(obs["depth"])
        if settings.bev:
            frame[OBS_BEV] = pack_bev(obs["bev"])
        frame[ACTION] = action
        frames.append(frame)
        executed = action
        if executed_of is not None:
            executed = bins.snap(np.asarray(executed_of(), dtype=np.float64)).astype(np.float32)
        if settings.action_noise > 0.0:
            noise = NOISE_CORRELATION * noise + innovation * noise_rng.standard_normal(2)
            executed = executed.copy()
            if executed[0] > -1.0:
                executed[0] = np.clip(executed[0] + noise[0], -1.0, 1.0)
            executed[1] = np.clip(executed[1] + noise[1], -1.0, 1.0)
        obs, _, terminated, truncated, info_end = env.step(executed)
        done = terminated or truncated
    future = pedestrian_future(np.stack(ped_xy), np.stack(ped_mask), np.stack(poses))
    for frame, fut in zip(frames, future, strict=True):
        frame[OBS_PEDESTRIANS_FUTURE] = fut
    termination = info_end.get("termination")
    if termination is None and settings.max_steps is not None and len(frames) >= settings.max_steps:
        termination = "max_steps"
    outcome = EpisodeOutcome(
        scenario=env.scenario,
        seed=int(seed),
        steps=len(frames),
        termination=termination,
        is_success=bool(info_end.get("is_success", False)),
        position_error=float(info_end["position_error"]),
        orientation_error=float(info_end["orientation_error"]),
        longitudinal_error=float(info_end["longitudinal_error"]),
        lateral_error=float(info_end["lateral_error"]),
        elapsed_time=float(info_end["elapsed_time"]),
        target_slot=int(info_end["target_slot"]),
        start_pose=[float(v) for v in start_pose],
        final_pose=[float(v) for v in _pose(env)],
        collided_with=list(info_end.get("collided_with", [])),
        max_pedestrians_seen=peak_peds,
        driver_stats=driver_stats(driver),
    )
    if not all(math.isfinite(v) for v in (outcome.position_error, outcome.orientation_error)):
        raise ValueError(f"Non-finite final errors for seed {seed}: {outcome}")
    return EpisodeRecording(frames=frames, outcome=outcome)
