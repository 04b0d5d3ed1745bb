"""The feature contract between the parking env, the dataset recorder and the ParkFormer policy.

One place for the LeRobot feature keys, their shapes and their meaning. The env emits them (through LeRobot's
``preprocess_observation``: a gym key ``goal`` becomes ``observation.goal``), the recorder writes them into a
LeRobotDataset, and the policy reads them. Frames and grids are those of :mod:`gym_parking.rig`.

Policy inputs (shapes are per frame, channel-first as the policy sees them):

``observation.images.{front,rear,left,right}``  (3, H, W) float in [0, 1] (H = W = 128 by default)
    The surround cameras in :data:`gym_parking.rig.CAMERA_NAMES` order. The size is a property of the dataset /
    env; the policy reads it from its ``input_features`` and scales the rig intrinsics to it.
``observation.state``  (4,) float32 = [speed m/s (signed, < 0 reversing), longitudinal acceleration m/s^2,
    road-wheel steer angle rad, gear (0 forward, 1 reverse)].
``observation.goal``  (3,) float32 = target slot centre and heading (x m, y m, psi rad) in the ego frame.
``observation.pedestrians``  (K=4, H=10, 7) float32: per pedestrian slot, oldest -> newest history at 10 Hz
    (the last row is the current time t): ego-frame-at-t position (2), velocity (2), acceleration (2), mask (1).
    Velocities are world-frame differences rotated into the ego frame (the ego's own motion does not leak in).
    Absent rows are all zero with mask 0. A slot keeps the same pedestrian over time.

Training-only targets (recorded from the true future; absent at evaluation time, where the losses they feed are
simply skipped):

``observation.pedestrians_future``  (K=4, F=10, 3) float32: for the same slots as ``observation.pedestrians``,
    positions at t+1 ... t+F (10 Hz) expressed in the ego frame *at time t* (the frame of the history, so past
    and future form one trajectory), and a mask (1 where the pedestrian exists at that future step; 0 after it
    leaves or after the end of the episode). Target of the pedestrian GRU's trajectory loss. It is recorded
    rather than obtained with ``observation_delta_indices`` because LeRobot applies those to every
    ``observation.*`` key, which would load and decode F extra frames of all four cameras per sample.
``observation.bev``  (rows, cols) uint8, bit-packed: bit c of a cell is set where class c of
    :data:`gym_parking.rig.BEV_CLASSES` is present (:func:`pack_bev` / :func:`unpack_bev`). The env's own ``bev``
    observation is the unpacked (5, rows, cols) {0, 1} form; the policy accepts both. Packed, a frame is 5x fewer
    values, which is what LeRobot's per-row conversion of array features costs (the 5-channel form made data
    loading 4x slower than the model update on CPU). Ground-truth BEV raster in the
    :class:`gym_parking.rig.BevSpec` convention (row i grows with ego x forward, column j with ego y left). It
    always covers the paper's extent [-10, 10] m x [-10, 10] m; the resolution is rows / 20 m
    (:data:`BEV_GT_SPEC` by default, 64 x 64 at 0.3125 m). The policy resamples it to its own grid. Used by
    ``perception=bev_gt`` (input) and by the auxiliary BEV-segmentation loss (target).
``observation.depth``  (4, h, w) float32 metres: per camera (CAMERA_NAMES order) the camera-frame z depth
    (the LSS depth, not the ray length) of the surface seen at each pixel, at a reduced resolution (default
    h = w = 16 = image size / 8, the backbone stride; downsample with the minimum over each block, i.e. the
    nearest surface). 0 where nothing is hit within :data:`DEPTH_MAX_M`. Target of the auxiliary depth loss.

Output:

``action``  (3,) float32 = [throttle_brake in [-1, 1] (> 0 throttle, < 0 brake), steer in [-1, 1], reverse in
    {0, 1}], the env's continuous controls, already snapped to :mod:`gym_parking.action_bins` by the recorder.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .rig import BEV_CLASSES, CAMERA_NAMES, BevSpec

OBS_IMAGE_PREFIX = "observation.images."
CAMERA_KEYS: tuple[str, ...] = tuple(f"{OBS_IMAGE_PREFIX}{name}" for name in CAMERA_NAMES)
IMAGE_SIZE: tuple[int, int] = (128, 128)
"""Default (height, width) of every camera."""

OBS_STATE = "observation.state"
STATE_NAMES: tuple[str, ...] = ("speed", "acceleration", "steer_angle", "gear")
STATE_DIM = len(STATE_NAMES)

OBS_GOAL = "observation.goal"
GOAL_NAMES: tuple[str, ...] = ("x", "y", "psi")
GOAL_DIM = len(GOAL_NAMES)

OBS_PEDESTRIANS = "observation.pedestrians"
MAX_PEDESTRIANS = 4
PED_HISTORY = 10
PED_FEATURE_NAMES: tuple[str, ...] = ("x", "y", "vx", "vy", "ax", "ay", "mask")
PED_FEATURES = len(PED_FEATURE_NAMES)

OBS_PEDESTRIANS_FUTURE = "observation.pedestrians_future"
PED_FUTURE = 10
PED_FUTURE_NAMES: tuple[str, ...] = ("x", "y", "mask")

OBS_BEV = "observation.bev"
BEV_GT_SPEC = BevSpec(resolution=0.3125)
"""Default grid of the recorded ground-truth raster (64 x 64 over the paper's [-10, 10] m extent)."""
NUM_BEV_CLASSES = len(BEV_CLASSES)

OBS_DEPTH = "observation.depth"
DEPTH_STRIDE = 8
"""Recorded depth maps are image size / DEPTH_STRIDE (the backbone stride of the policy)."""
DEPTH_MAX_M = 12.5
"""Depth beyond this (E2E Parking's last depth bin edge) is recorded as 0 (no hit)."""

ACTION = "action"
ACTION_NAMES: tuple[str, ...] = ("throttle_brake", "steer", "reverse")
ACTION_DIM = len(ACTION_NAMES)

OPTIONAL_KEYS: tuple[str, ...] = (OBS_PEDESTRIANS_FUTURE, OBS_BEV, OBS_DEPTH)
"""Keys the policy can train or run without (training targets, or the bev_gt input)."""


def lerobot_dataset_features(
    image_size: tuple[int, int] = IMAGE_SIZE,
    *,
    use_videos: bool = True,
    cameras: bool = True,
    bev_shape: tuple[int, int] | None = BEV_GT_SPEC.shape,
    depth: bool = True,
    pedestrians_future: bool = True,
) -> dict[str, dict[str, Any]]:
    """The ``features`` argument of ``LeRobotDataset.create`` for this contract.

    Args:
        image_size: (height, width) of the cameras.
        use_videos: store cameras as ``video`` (else ``image``, PNG).
        cameras: include the four cameras (False: a camera-free dataset for ``perception=bev_gt``, which then
            needs ``bev_shape``).
        bev_shape: (rows, cols) of the GT BEV raster over [-10, 10] m, or None to leave ``observation.bev`` out.
        depth: include ``observation.depth`` at image size / :data:`DEPTH_STRIDE`.
        pedestrians_future: include ``observation.pedestrians_future``.
    """
    h, w = image_size
    cam_dtype = "video" if use_videos else "image"
    if not cameras and depth:
        raise ValueError("depth targets need the cameras (cameras=False with depth=True)")
    feats: dict[str, dict[str, Any]] = {}
    if cameras:
        feats.update(
            {
                key: {"dtype": cam_dtype, "shape": (h, w, 3), "names": ["height", "width", "channels"]}
                for key in CAMERA_KEYS
            }
        )
    feats[OBS_STATE] = {"dtype": "float32", "shape": (STATE_DIM,), "names": list(STATE_NAMES)}
    feats[OBS_GOAL] = {"dtype": "float32", "shape": (GOAL_DIM,), "names": list(GOAL_NAMES)}
    feats[OBS_PEDESTRIANS] = {
        "dtype": "float32",
        "shape": (MAX_PEDESTRIANS, PED_HISTORY, PED_FEATURES),
        "names": ["pedestrian", "time", "feature"],
    }
    if pedestrians_future:
        feats[OBS_PEDESTRIANS_FUTURE] = {
            "dtype": "float32",
            "shape": (MAX_PEDESTRIANS, PED_FUTURE, len(PED_FUTURE_NAMES)),
            "names": ["pedestrian", "time", "feature"],
        }
    if bev_shape is not None:
        feats[OBS_BEV] = {"dtype": "uint8", "shape": tuple(bev_shape), "names": ["row", "col"]}
    if depth:
        feats[OBS_DEPTH] = {
            "dtype": "float32",
            "shape": (len(CAMERA_NAMES), h // DEPTH_STRIDE, w // DEPTH_STRIDE),
            "names": ["camera", "row", "col"],
        }
    feats[ACTION] = {"dtype": "float32", "shape": (ACTION_DIM,), "names": list(ACTION_NAMES)}
    return feats


def pack_bev(masks: np.ndarray) -> np.ndarray:
    """(..., C, rows, cols) {0, 1} masks (C <= 8) -> (..., rows, cols) uint8 with bit c set where mask c is."""
    masks = np.asarray(masks)
    if masks.ndim < 3 or masks.shape[-3] > 8:
        raise ValueError(f"pack_bev needs (..., C <= 8, rows, cols) masks, got shape {masks.shape}")
    weights = (1 << np.arange(masks.shape[-3], dtype=np.uint16)).reshape(-1, 1, 1)
    return ((masks != 0).astype(np.uint16) * weights).sum(axis=-3).astype(np.uint8)


def unpack_bev(packed: np.ndarray, channels: int = NUM_BEV_CLASSES) -> np.ndarray:
    """Inverse of :func:`pack_bev`: (..., rows, cols) uint8 -> (..., channels, rows, cols) uint8 in {0, 1}."""
    packed = np.asarray(packed).astype(np.uint8)
    bits = np.arange(channels, dtype=np.uint8).reshape(-1, 1, 1)
    return (packed[..., None, :, :] >> bits) & 1
