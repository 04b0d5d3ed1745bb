"""Pure geometry for the expert: rear-axle/centre conversion, path sampling, footprints and a clearance map.

Conventions follow ``gym_parking.vehicle``: world frame x east, y north, yaw counter-clockwise from +x. The planner
and the tracker work on the REAR AXLE, because the kinematic bicycle model moves the rear axle along circles of
radius ``wheelbase / tan(steer)``; the env reports the BODY CENTRE, ``rear_axle_offset`` ahead of it.

A path is a list of ``Primitive``s (constant curvature, one driving direction, a length). ``sample_primitives``
turns one into dense arrays; the whole planner and the tracker use those arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..layout import Box, Scene
from ..vehicle import VehicleParams


@dataclass(frozen=True)
class Primitive:
    """A constant-curvature piece of path driven in one direction."""

    curvature: float
    """Signed curvature of the rear-axle path, 1/m (positive = centre of the circle on the car's left)."""
    direction: int
    """+1 forward, -1 reverse."""
    length: float
    """Arc length, m (>= 0)."""


def centre_to_rear(x: float, y: float, yaw: float, offset: float) -> tuple[float, float, float]:
    """Rear-axle pose of a car whose body centre is at (x, y, yaw)."""
    return x - offset * math.cos(yaw), y - offset * math.sin(yaw), yaw


def rear_to_centre(x: float, y: float, yaw: float, offset: float) -> tuple[float, float, float]:
    """Body-centre pose of a car whose rear axle is at (x, y, yaw)."""
    return x + offset * math.cos(yaw), y + offset * math.sin(yaw), yaw


def integrate_primitive(
    x0: float, y0: float, yaw0: float, curvature: float, signed_dist: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poses reached by driving ``signed_dist`` (negative = reverse) along a constant-curvature arc."""
    u = np.asarray(signed_dist, dtype=np.float64)
    if abs(curvature) < 1e-9:
        return x0 + u * math.cos(yaw0), y0 + u * math.sin(yaw0), np.full_like(u, yaw0)
    yaw = yaw0 + curvature * u
    x = x0 + (np.sin(yaw) - math.sin(yaw0)) / curvature
    y = y0 - (np.cos(yaw) - math.cos(yaw0)) / curvature
    return x, y, yaw


@dataclass
class SampledPath:
    """Dense samples of a rear-axle path (all arrays share one length N)."""

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    curvature: np.ndarray
    """Curvature of the primitive the sample starts (the last sample keeps its primitive's)."""
    direction: np.ndarray
    """+1 / -1 driving direction at each sample."""
    s: np.ndarray
    """Cumulative driven (unsigned) distance from the path start, m."""
    primitives: list[Primitive]

    @property
    def length(self) -> float:
        return float(self.s[-1]) if len(self.s) else 0.0

    @property
    def end_pose(self) -> tuple[float, float, float]:
        return float(self.x[-1]), float(self.y[-1]), float(self.yaw[-1])

    def poses(self) -> np.ndarray:
        """(N, 3) rear-axle poses."""
        return np.stack([self.x, self.y, self.yaw], axis=1)


def sample_primitives(
    start: tuple[float, float, float], primitives: list[Primitive], step: float = 0.05
) -> SampledPath:
    """Sample a chain of primitives from a rear-axle start pose about every ``step`` metres.

    Every primitive contributes its end point exactly, so cusps and curvature changes are sample points.
    """
    xs, ys, yaws, ks, ds, ss = (
        [np.array([start[0]])],
        [np.array([start[1]])],
        [np.array([start[2]])],
        [],
        [],
        [],
    )
    x0, y0, yaw0 = start
    s0 = 0.0
    ss.append(np.array([0.0]))
    for p in primitives:
        n = max(1, math.ceil(p.length / step))
        sig = np.linspace(0.0, p.length, n + 1)[1:]
        x, y, yaw = integrate_primitive(x0, y0, yaw0, p.curvature, p.direction * sig)
        xs.append(x)
        ys.append(y)
        yaws.append(yaw)
        ks.append(np.full(n, p.curvature))
        ds.append(np.full(n, p.direction, dtype=np.int8))
        ss.append(s0 + sig)
        x0, y0, yaw0, s0 = float(x[-1]), float(y[-1]), float(yaw[-1]), s0 + p.length
    if primitives:
        # Sample i starts the primitive of sample i+1; the last sample keeps the last primitive's values.
        k = np.concatenate(ks)
        d = np.concatenate(ds)
        k = np.concatenate([k, k[-1:]])
        d = np.concatenate([d, d[-1:]])
    else:
        k = np.zeros(1)
        d = np.ones(1, dtype=np.int8)
    return SampledPath(
        np.concatenate(xs),
        np.concatenate(ys),
        np.concatenate(yaws),
        k,
        d,
        np.concatenate(ss),
        list(primitives),
    )


def primitives_end(
    start: tuple[float, float, float], primitives: list[Primitive]
) -> tuple[float, float, float]:
    """End pose of a chain of primitives (no sampling)."""
    x, y, yaw = start
    for p in primitives:
        xe, ye, yawe = integrate_primitive(x, y, yaw, p.curvature, p.direction * p.length)
        x, y, yaw = float(xe), float(ye), float(yawe)
    return x, y, yaw


def merge_primitives(primitives: list[Primitive], min_length: float = 1e-4) -> list[Primitive]:
    """Drop zero-length pieces and merge neighbours with the same curvature and direction."""
    out: list[Primitive] = []
    for p in primitives:
        if p.length < min_length:
            continue
        if out and out[-1].direction == p.direction and abs(out[-1].curvature - p.curvature) < 1e-9:
            out[-1] = Primitive(p.curvature, p.direction, out[-1].length + p.length)
        else:
            out.append(p)
    return out


def footprint_template(params: VehicleParams, spacing: float = 0.2) -> np.ndarray:
    """(P, 2) points on the car's outline and centre line in the REAR-AXLE frame (x forward, y left).

    Outline points are at most ``spacing`` apart, so an obstacle edge or corner that reaches into the car comes
    within ``spacing / 2`` of a point: checking ``clearance > margin`` with ``margin >= spacing / 2`` is safe.
    """
    rear = -(params.length / 2.0 - params.rear_axle_offset)
    front = rear + params.length
    hw = params.width / 2.0
    nx = max(2, math.ceil(params.length / spacing) + 1)
    ny = max(2, math.ceil(params.width / spacing) + 1)
    xs = np.linspace(rear, front, nx)
    ys = np.linspace(-hw, hw, ny)
    pts = [np.stack([xs, np.full(nx, -hw)], 1), np.stack([xs, np.full(nx, hw)], 1)]
    pts += [np.stack([np.full(ny, rear), ys], 1), np.stack([np.full(ny, front), ys], 1)]
    pts.append(np.stack([xs, np.zeros(nx)], 1))  # interior: catches a small box fully inside the outline
    return np.unique(np.round(np.concatenate(pts), 6), axis=0)


def transform_points(poses: np.ndarray, local: np.ndarray) -> np.ndarray:
    """World points (N, P, 2) of car-frame points ``local`` (P, 2) at poses (N, 3)."""
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    px = poses[:, 0:1] + c * local[None, :, 0] - s * local[None, :, 1]
    py = poses[:, 1:2] + s * local[None, :, 0] + c * local[None, :, 1]
    return np.stack([px, py], axis=-1)


def box_corners(box: Box) -> np.ndarray:
    """Corners (4, 2) of a scene box."""
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    hl, hw = box.length / 2.0, box.width / 2.0
    local = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])
    return local @ np.array([[c, s], [-s, c]]) + np.array([box.x, box.y])


class ClearanceMap:
    """Euclidean distance (m) from any point to the nearest static obstacle or the map edge, on a grid.

    Built once per episode with ``cv2.distanceTransform`` (a few ms); a lookup is one array index. Values are
    reduced by 1.5 cells (the query point and the obstacle edge may each sit up to 0.71 cell from the cell centres
    the transform measures between), so the grid never over-states clearance.
    """

    def __init__(
        self,
        scene: Scene,
        resolution: float = 0.025,
        region: tuple[float, float, float, float] | None = None,
        pad: float = 0.5,
    ) -> None:
        """Rasterise ``scene.boxes``; only ``region`` (x0, y0, x1, y1; clipped to the map) counts as free.

        A region around the start and the goal keeps the grid small enough for a fine resolution (the fine grid
        keeps the conservative offset, 1.5 cells, small against the 0.33 m between a parked car and the kerb).
        """
        bx0, by0, bx1, by1 = scene.bounds
        if region is None:
            region = scene.bounds
        x0, y0 = max(bx0, region[0]), max(by0, region[1])
        x1, y1 = min(bx1, region[2]), min(by1, region[3])
        self.resolution = resolution
        self.origin = (x0 - pad, y0 - pad)
        self.region = (x0, y0, x1, y1)
        self.cols = math.ceil((x1 - x0 + 2 * pad) / resolution)
        self.rows = math.ceil((y1 - y0 + 2 * pad) / resolution)
        free = np.zeros((self.rows, self.cols), dtype=np.uint8)
        # Inside the region (within the map) is free; leaving the map ends an episode, so its edge is an obstacle.
        c0, r0 = self._cell(x0, y0)
        c1, r1 = self._cell(x1, y1)
        free[r0:r1, c0:c1] = 1
        for box in scene.boxes:
            pix = (box_corners(box) - np.array(self.origin)) / resolution - 0.5
            cv2.fillConvexPoly(free, np.round(pix * 16).astype(np.int32), 0, lineType=cv2.LINE_8, shift=4)
        dist = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        self.dist = np.maximum(dist * resolution - 1.5 * resolution, 0.0).astype(np.float32)
        self._flat = self.dist.ravel()

    def _cell(self, x: float, y: float) -> tuple[int, int]:
        return int((x - self.origin[0]) / self.resolution), int((y - self.origin[1]) / self.resolution)

    def clearance(self, pts: np.ndarray) -> np.ndarray:
        """Clearance (m) at world points ``pts`` (..., 2). The grid's border lies outside the map (clearance 0),
        so clamping indices onto it is exact for points beyond the grid."""
        inv = 1.0 / self.resolution
        c = ((pts[..., 0] - self.origin[0]) * inv).astype(np.int64)
        r = ((pts[..., 1] - self.origin[1]) * inv).astype(np.int64)
        np.minimum(np.maximum(c, 0, out=c), self.cols - 1, out=c)
        np.minimum(np.maximum(r, 0, out=r), self.rows - 1, out=r)
        return self._flat[r * self.cols + c]

    def pose_clearance(self, poses: np.ndarray, template: np.ndarray) -> np.ndarray:
        """Smallest clearance of the car outline at each rear-axle pose (N, 3) -> (N,)."""
        if len(poses) == 0:
            return np.zeros(0, dtype=np.float32)
        return self.clearance(transform_points(poses, template)).min(axis=1)


class CarChecker:
    """Fast collision test of the car outline against a ``ClearanceMap`` with a safety margin.

    Three stages, each vectorised over poses: (1) five circles that cover the car: all clear of the margin ->
    free; (2) discs inside the car along its centre line: one within the margin of an obstacle -> blocked;
    (3) only the poses left undecided pay the exact outline test.
    """

    def __init__(self, cmap: ClearanceMap, params: VehicleParams, margin: float, circles: int = 5) -> None:
        self.cmap = cmap
        self.margin = margin
        rear = -(params.length / 2.0 - params.rear_axle_offset)
        hw = params.width / 2.0
        seg = params.length / circles
        self.cover = np.stack([rear + seg * (np.arange(circles) + 0.5), np.zeros(circles)], axis=1)
        self.cover_radius = math.hypot(seg / 2.0, hw)
        n_in = max(2, math.ceil((params.length - 2 * hw) / 0.4) + 1)
        self.inner = np.stack(
            [np.linspace(rear + hw, rear + params.length - hw, n_in), np.zeros(n_in)], axis=1
        )
        self.half_width = hw
        self.template = footprint_template(params, spacing=min(0.2, 2 * margin))

    def approx_clearance(self, poses: np.ndarray) -> np.ndarray:
        """A lower bound of the outline's clearance at each pose (from the covering circles), (N,)."""
        if len(poses) == 0:
            return np.zeros(0, dtype=np.float32)
        return self.cmap.clearance(transform_points(poses, self.cover)).min(axis=1) - self.cover_radius

    def free(self, poses: np.ndarray, approx: np.ndarray | None = None) -> bool:
        """Whether the outline keeps more than ``margin`` from every obstacle at all poses (N, 3)."""
        return bool(self.free_groups(poses[None], None if approx is None else approx[None])[0])

    def free_groups(self, poses: np.ndarray, approx: np.ndarray | None = None) -> np.ndarray:
        """``free`` for each of G groups of poses (G, N, 3) at once -> (G,) bool."""
        g, n = poses.shape[:2]
        flat = poses.reshape(-1, 3)
        if approx is None:
            approx = self.approx_clearance(flat).reshape(g, n)
        undecided = ~(approx > self.margin)
        ok = np.ones(g, dtype=bool)
        if not undecided.any():
            return ok
        sel = undecided.reshape(-1)
        rest = flat[sel]
        owner = np.repeat(np.arange(g), n)[sel]
        inner = self.cmap.clearance(transform_points(rest, self.inner)).min(axis=1)
        blocked = inner <= self.half_width + self.margin
        ok[owner[blocked]] = False
        keep = ~blocked & ok[owner]
        if keep.any():
            exact = self.cmap.pose_clearance(rest[keep], self.template) > self.margin
            ok[owner[keep][~exact]] = False
        return ok


def box_sdf(
    points: np.ndarray, poses: np.ndarray, x_min: float, x_max: float, half_width: float
) -> np.ndarray:
    """Signed distance from points (M, 2) to car rectangles at rear-axle poses (N, 3) -> (N, M).

    The rectangle spans ``[x_min, x_max] x [-half_width, half_width]`` in each pose's frame; negative inside.
    """
    dx = points[None, :, 0] - poses[:, 0:1]
    dy = points[None, :, 1] - poses[:, 1:2]
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    lx = c * dx + s * dy
    ly = -s * dx + c * dy
    cx = 0.5 * (x_min + x_max)
    qx = np.abs(lx - cx) - 0.5 * (x_max - x_min)
    qy = np.abs(ly) - half_width
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    return outside + inside
