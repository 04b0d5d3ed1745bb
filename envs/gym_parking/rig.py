"""The sensor rig: the four surround cameras and the ego-centred BEV grid.

This module is the one definition of camera placement, intrinsics, extrinsics and the BEV grid. The renderer, the
dataset recorder (which writes the rig into the dataset's metadata) and the policy's LSS lifting all import it.

Frames:
- ego frame: origin at the centre of the ego footprint on the ground, x forward, y left, z up (metres).
- camera frame: OpenCV convention, x right, y down, z along the optical axis.
- BEV grid: ``bev[i, j]`` covers ego-frame x in ``[x_min + i*res, x_min + (i+1)*res)`` and y in
  ``[y_min + j*res, y_min + (j+1)*res)``; i.e. row index grows with x (forward), column index grows with y (left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CAMERA_NAMES: tuple[str, ...] = ("front", "rear", "left", "right")


@dataclass(frozen=True)
class CameraSpec:
    """A pinhole camera rigidly mounted on the ego car (E2E Parking's placement)."""

    name: str
    position: tuple[float, float, float]
    """Mount point in the ego frame, m."""
    yaw_deg: float
    """Heading of the optical axis in the ego frame, degrees (0 = forward, 90 = left)."""
    pitch_deg: float
    """Pitch of the optical axis, degrees (negative looks down)."""
    fov_deg: float = 100.0
    """Horizontal field of view, degrees."""

    def intrinsics(self, width: int, height: int) -> np.ndarray:
        """3x3 pinhole matrix K for an image of ``width`` x ``height`` pixels (square pixels)."""
        f = (width / 2.0) / math.tan(math.radians(self.fov_deg) / 2.0)
        return np.array([[f, 0.0, width / 2.0], [0.0, f, height / 2.0], [0.0, 0.0, 1.0]], dtype=np.float64)

    def rotation_cam_to_ego(self) -> np.ndarray:
        """3x3 rotation taking camera-frame vectors to the ego frame."""
        yaw, pitch = math.radians(self.yaw_deg), math.radians(self.pitch_deg)
        # Optical axis (camera z), camera x (right) and camera y (down) expressed in the ego frame.
        forward = np.array(
            [math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), math.sin(pitch)]
        )
        right = np.array([math.sin(yaw), -math.cos(yaw), 0.0])
        down = np.cross(forward, right)
        return np.stack([right, down, forward], axis=1)

    def extrinsics(self) -> np.ndarray:
        """4x4 homogeneous transform camera -> ego (``p_ego = T @ p_cam``)."""
        t = np.eye(4)
        t[:3, :3] = self.rotation_cam_to_ego()
        t[:3, 3] = self.position
        return t


DEFAULT_RIG: tuple[CameraSpec, ...] = (
    CameraSpec("front", (1.5, 0.0, 1.5), yaw_deg=0.0, pitch_deg=0.0),
    CameraSpec("rear", (-2.2, 0.0, 1.5), yaw_deg=180.0, pitch_deg=-30.0),
    CameraSpec("left", (0.0, 0.8, 1.5), yaw_deg=90.0, pitch_deg=-40.0),
    CameraSpec("right", (0.0, -0.8, 1.5), yaw_deg=-90.0, pitch_deg=-40.0),
)


def rig_intrinsics(width: int, height: int, rig: tuple[CameraSpec, ...] = DEFAULT_RIG) -> np.ndarray:
    """Stacked intrinsics (num_cams, 3, 3) in ``rig`` order."""
    return np.stack([c.intrinsics(width, height) for c in rig])


def rig_extrinsics(rig: tuple[CameraSpec, ...] = DEFAULT_RIG) -> np.ndarray:
    """Stacked camera->ego transforms (num_cams, 4, 4) in ``rig`` order."""
    return np.stack([c.extrinsics() for c in rig])


def project_ego_points(
    cam: CameraSpec, points_ego: np.ndarray, width: int, height: int
) -> tuple[np.ndarray, np.ndarray]:
    """Project ego-frame points (N, 3) to pixels.

    Returns:
        uv: (N, 2) pixel coordinates (u right, v down; pixel centres at integer + 0.5).
        depth: (N,) z in the camera frame, m (points with depth <= 0 are behind the camera).
    """
    t = cam.extrinsics()
    r, p = t[:3, :3], t[:3, 3]
    pc = (np.asarray(points_ego, dtype=np.float64) - p) @ r  # = R^T (x - p)
    k = cam.intrinsics(width, height)
    z = pc[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = (pc[:, :2] / z[:, None]) * np.array([k[0, 0], k[1, 1]]) + np.array([k[0, 2], k[1, 2]])
    return uv, z


@dataclass(frozen=True)
class BevSpec:
    """Ego-centred bird's-eye-view grid. The paper's grid: [-10, 10] m on both axes at 0.1 m (200 x 200)."""

    x_min: float = -10.0
    x_max: float = 10.0
    y_min: float = -10.0
    y_max: float = 10.0
    resolution: float = 0.1

    def __post_init__(self) -> None:
        if self.resolution <= 0 or self.x_max <= self.x_min or self.y_max <= self.y_min:
            raise ValueError(f"Invalid BEV grid {self}: need resolution > 0 and max > min on both axes.")

    @property
    def shape(self) -> tuple[int, int]:
        """(rows along x, columns along y)."""
        return (
            int(round((self.x_max - self.x_min) / self.resolution)),
            int(round((self.y_max - self.y_min) / self.resolution)),
        )

    def cell_of(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Integer (row, col) of ego-frame points; may fall outside the grid."""
        i = np.floor((np.asarray(x) - self.x_min) / self.resolution).astype(np.int64)
        j = np.floor((np.asarray(y) - self.y_min) / self.resolution).astype(np.int64)
        return i, j

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Ego-frame x (rows,) and y (cols,) of the cell centres."""
        nx, ny = self.shape
        xs = self.x_min + (np.arange(nx) + 0.5) * self.resolution
        ys = self.y_min + (np.arange(ny) + 0.5) * self.resolution
        return xs, ys


BEV_CLASSES: tuple[str, ...] = ("ego", "vehicle", "pedestrian", "target", "obstacle")
"""Channels of the ground-truth BEV raster (binary masks; a cell with none set is free space)."""
