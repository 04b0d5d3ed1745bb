"""Rendering of the parking world: four perspective surround cameras, the ground-truth BEV raster and a top view.

The cameras see the scene as a 3D world: a flat ground plane (asphalt, white painted lines, a red "T" in the target
slot), the scene's boxes extruded to their height with flat-shaded faces, pedestrians as upright octagonal prisms
and a sky above the horizon. Images are true pinhole projections with the intrinsics and extrinsics of ``rig.py``, so
lifting a pixel with those matrices lands on the world point it shows (up to the rasteriser's half pixel).

How (docs/rendering.md has the long form and the speed figures):

- Ground: one top-down texture per scene (``GROUND_RESOLUTION`` m/px: asphalt, lines, the T). The cameras have no
  roll and ride rigidly on the flat ground, so each camera's horizon is a fixed image row and the ego-frame ground
  point seen by every pixel below it is a constant: per frame one affine map (``cv2.transform``) takes those points
  to texture coordinates and ``cv2.remap`` samples the texture (bilinear). The rows above the horizon are copied from
  a precomputed sky band; rays that point up never reach the ground lookup.
- Objects: every box and pedestrian is a convex prism made of planar quads. Per frame one matrix product takes all
  vertices to all cameras (camera coordinates, fixed-point pixels, frustum-plane distances); faces are culled (back
  faces, beyond ``max_range``, outside the view frustum by outcodes, edge-on slivers), sorted far to near by the 2D
  distance from the camera to the object's footprint (painter's algorithm) and filled with ``cv2.fillConvexPoly``.
  Faces crossing the near plane are clipped (Sutherland-Hodgman) in camera coordinates. Long walls and kerbs are cut
  into pieces of at most ``_MAX_PIECE`` m so that the painter's order holds for them too.
- Depth (optional): the same fills also write a face id image; depth is evaluated per pixel from the plane of that
  face (``1/z`` is affine in the pixel coordinates; id 0 is the ground plane), so depth and colour always describe
  the same surface.

The ego car is not drawn in its own cameras.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np

from .layout import KIND_OBSTACLE, KIND_VEHICLE, Box, Scene, Slot
from .pedestrians import PEDESTRIAN_HEIGHT, PEDESTRIAN_RADIUS
from .rig import BEV_CLASSES, DEFAULT_RIG, BevSpec, CameraSpec
from .vehicle import VehicleParams, footprint

MAX_DEPTH = 1000.0
"""Depth of the sky and cap of every depth value, m."""
NEAR_PLANE = 0.05
"""Camera-frame z of the near clipping plane, m."""
MIN_FACE_AREA = 0.5
"""Faces whose image is smaller than this (square pixels) are not drawn (edge-on slivers)."""
DEFAULT_MAX_RANGE = 30.0
"""Objects whose footprint is farther than this from a camera are not drawn in it (the ground still is), m."""
GROUND_RESOLUTION = 0.05
"""Metres per pixel of the pre-rendered ground texture."""
GROUND_MARGIN = 5.0
"""Ground texture drawn beyond the scene bounds, m (past it the ground has the border colour)."""

ASPHALT = (88, 88, 92)
OUTSIDE = (104, 112, 96)
"""Ground beyond the scene bounds (the edge of the map)."""
LINE_WHITE = (235, 235, 230)
TARGET_RED = (215, 30, 35)
SKY_HORIZON = (205, 222, 238)
SKY_ZENITH = (100, 150, 215)
PED_CLOTHES = (45, 75, 150)
PED_SKIN = (225, 175, 140)
EGO_COLOUR = (240, 40, 220)
"""Ego car in the top view (magenta: no parked car has it)."""

_DEFAULT_EGO = VehicleParams()

_SHIFT = 4
"""Fractional bits of the fixed-point vertices given to OpenCV's fillers (1/16 px)."""
_ONE = float(1 << _SHIFT)
_NCOL = 10
"""Per-vertex, per-camera quantities of a frame (see ``SceneRenderer._camera_columns``)."""
_BEV_SHRINK = 0.75
"""Share of the filler's half-cell overdraw taken off BEV rectangles: measured on random rectangles, it balances the
cells set outside against those missed inside (so BEV areas are unbiased, boundaries right to within a cell)."""
_BEV_CIRCLE_SHRINK = 0.4
"""The same for the pedestrian discs, in cells of radius."""
_MAX_PIECE = 5.0
"""Boxes longer than this are cut into pieces for the painter's sort; cars (< 5 m) stay whole."""
_PED_BODY_TOP = 0.82
"""Fraction of the pedestrian height that is body (clothes colour); the rest is the head (skin colour)."""
_PED_HEAD_RADIUS = 0.55
"""Head radius as a fraction of PEDESTRIAN_RADIUS."""

# Two fixed lights (key and fill, azimuths in the world frame) shade the vertical faces by their normal so that
# neighbouring faces of a box differ and edges stay visible; tops get full brightness. No shadows, no specular.
_KEY_AZIMUTH = math.radians(30.0)
_FILL_AZIMUTH = math.radians(150.0)


def face_shade(normal: np.ndarray) -> np.ndarray:
    """Brightness factor (F,) in (0, 1] of faces with world-frame unit normals ``normal`` (F, 3)."""
    n = np.asarray(normal, dtype=np.float64)
    key = np.maximum(n[:, 0] * math.cos(_KEY_AZIMUTH) + n[:, 1] * math.sin(_KEY_AZIMUTH), 0.0)
    fill = np.maximum(n[:, 0] * math.cos(_FILL_AZIMUTH) + n[:, 1] * math.sin(_FILL_AZIMUTH), 0.0)
    side = 0.45 + 0.45 * key + 0.22 * fill
    return np.where(n[:, 2] > 0.5, 1.0, side)


def shaded_colours(colours: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Flat-shaded face colours (F, 3) int from base colours (F, 3) and world normals (F, 3)."""
    shade = face_shade(normal)[:, None]
    return np.clip(np.rint(np.asarray(colours, dtype=np.float64) * shade), 0, 255).astype(np.int64)


def yaw_matrix(yaw: float) -> np.ndarray:
    """3x3 rotation about the world z axis (ego frame -> world frame for an ego heading ``yaw``)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def camera_pose_world(cam: CameraSpec, ego_pose: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Rotation (3, 3) camera -> world and position (3,) of ``cam`` for an ego body-centre pose (x, y, yaw)."""
    rz = yaw_matrix(ego_pose[2])
    ext = cam.extrinsics()
    return rz @ ext[:3, :3], np.array([ego_pose[0], ego_pose[1], 0.0]) + rz @ ext[:3, 3]


def clip_polygon_near(poly_cam: np.ndarray, near: float = NEAR_PLANE) -> np.ndarray:
    """Sutherland-Hodgman clip of a planar polygon (K, 3) in camera coordinates to the half-space z >= ``near``.

    Returns the clipped polygon (L, 3) in the same winding; L is 0 when the polygon lies wholly in front of the
    near plane's far side (behind the camera), and at most K + 1 for a convex input.
    """
    out: list[np.ndarray] = []
    n = len(poly_cam)
    for i in range(n):
        a, b = poly_cam[i], poly_cam[(i + 1) % n]
        a_in, b_in = a[2] >= near, b[2] >= near
        if a_in:
            out.append(a)
        if a_in != b_in:
            out.append(a + (near - a[2]) / (b[2] - a[2]) * (b - a))
    return np.array(out, dtype=np.float64).reshape(-1, 3)


def ground_ray_z(cam: CameraSpec, width: int, height: int) -> np.ndarray:
    """Ego-frame z component (H, W) of the ray through each pixel centre, scaled so that its camera-frame z is 1.

    Negative where the pixel sees the ground; the z-depth of the ground there is ``-cam.position[2] / ray_z``.
    """
    k_inv = np.linalg.inv(cam.intrinsics(width, height))
    r = cam.rotation_cam_to_ego()
    u = np.arange(width) + 0.5
    v = np.arange(height) + 0.5
    # Only the third row of R @ K^-1 matters: z = a u + b v + c.
    row = r[2] @ k_inv
    return row[0] * u[None, :] + row[1] * v[:, None] + row[2]


def pixel_ground_points(cam: CameraSpec, width: int, height: int, max_dist: float = 5000.0) -> np.ndarray:
    """Ego-frame ground point (H, W, 2) seen through each pixel centre (the flat ground z = 0).

    Constant per camera because the camera is rigid on the ego and the ground is flat. Pixels at or above the
    horizon (and rays that meet the ground farther than ``max_dist``) get a point ``max_dist`` away along the ray's
    horizontal direction, which lands outside any ground texture.
    """
    k_inv = np.linalg.inv(cam.intrinsics(width, height))
    u, v = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    rays = np.stack([u, v, np.ones_like(u)], axis=-1) @ (cam.rotation_cam_to_ego() @ k_inv).T  # camera z = 1
    pos = np.asarray(cam.position, dtype=np.float64)
    with np.errstate(divide="ignore"):
        t = np.where(rays[..., 2] < 0.0, -pos[2] / rays[..., 2], np.inf)
    horiz = rays[..., :2]
    reach = np.minimum(t * np.linalg.norm(horiz, axis=-1), max_dist)
    unit = horiz / np.maximum(np.linalg.norm(horiz, axis=-1, keepdims=True), 1e-12)
    return pos[:2] + unit * reach[..., None]


@dataclass(frozen=True)
class GroundFrame:
    """Placement of a top-down raster over the world: pixel (col, row) centre at (x0 + (col + .5) res,
    y1 - (row + .5) res), so rows run north to south like a map."""

    x0: float
    y1: float
    res: float
    cols: int
    rows: int

    def world_to_pixel(self) -> np.ndarray:
        """3x3 affine taking world (X, Y, 1) to pixel index coordinates (col, row, 1)."""
        s = 1.0 / self.res
        return np.array([[s, 0.0, -self.x0 * s - 0.5], [0.0, -s, self.y1 * s - 0.5], [0.0, 0.0, 1.0]])

    def to_fixed(self, xy: np.ndarray) -> np.ndarray:
        """World points (..., 2) to int32 fixed-point pixel coordinates (..., 2) for OpenCV's drawing functions."""
        m = self.world_to_pixel()
        col = xy[..., 0] * m[0, 0] + m[0, 2]
        row = xy[..., 1] * m[1, 1] + m[1, 2]
        return np.rint(np.stack([col, row], axis=-1) * _ONE).astype(np.int32)


def target_marking(slot: Slot) -> list[np.ndarray]:
    """World polygons (4, 2) of the red "T" painted in a slot: the bar across the slot near its heading end, the stem
    along the slot axis towards the other end (so the T reads upright for a car that faces ``slot.yaw``)."""
    c, s = math.cos(slot.yaw), math.sin(slot.yaw)
    rot = np.array([[c, -s], [s, c]])
    half_l, half_w = slot.length / 2.0, slot.width / 2.0
    thick = min(0.3, 0.12 * slot.width)
    bar_u = 0.55 * half_l
    bar = np.array(
        [
            [bar_u - thick / 2, -0.7 * half_w],
            [bar_u + thick / 2, -0.7 * half_w],
            [bar_u + thick / 2, 0.7 * half_w],
            [bar_u - thick / 2, 0.7 * half_w],
        ]
    )
    stem = np.array(
        [
            [-0.55 * half_l, -thick / 2],
            [bar_u - thick / 2, -thick / 2],
            [bar_u - thick / 2, thick / 2],
            [-0.55 * half_l, thick / 2],
        ]
    )
    return [p @ rot.T + np.array([slot.x, slot.y]) for p in (bar, stem)]


def line_polygon(a: tuple[float, float], b: tuple[float, float], width: float) -> np.ndarray:
    """World rectangle (4, 2) of a painted line of ``width`` from ``a`` to ``b`` (square ends at a and b)."""
    pa, pb = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    d = pb - pa
    n = np.array([-d[1], d[0]]) / max(float(np.hypot(*d)), 1e-9) * (width / 2.0)
    return np.array([pa - n, pb - n, pb + n, pa + n])


def paint_ground(
    scene: Scene, res: float = GROUND_RESOLUTION, margin: float = GROUND_MARGIN
) -> tuple[np.ndarray, GroundFrame]:
    """Top-down ground texture of a scene: uint8 (rows, cols, 3) RGB and its ``GroundFrame``.

    Asphalt inside ``scene.bounds``, ``OUTSIDE`` in the margin, the white lines of ``scene.lines`` and the red T of the
    target slot, anti-aliased. The lines depend only on the layout, which episodes share: they are painted once per
    layout (a small cache) and only the T is painted per scene.
    """
    key = (
        tuple(scene.bounds),
        tuple(map(tuple, map(np.ravel, scene.lines))),
        float(scene.line_width),
        res,
        margin,
    )
    base, frame = _painted_layout(key)
    tex = base.copy()
    for poly in target_marking(scene.target):
        cv2.fillConvexPoly(tex, frame.to_fixed(poly), TARGET_RED, cv2.LINE_AA, _SHIFT)
    return tex, frame


@lru_cache(maxsize=4)
def _painted_layout(key: tuple) -> tuple[np.ndarray, GroundFrame]:
    """Asphalt, margin and lines of a layout (see ``paint_ground``); read-only, shared between scenes."""
    (x_min, y_min, x_max, y_max), lines, line_width, res, margin = key
    x0, y0, x1, y1 = x_min - margin, y_min - margin, x_max + margin, y_max + margin
    frame = GroundFrame(x0, y1, res, int(math.ceil((x1 - x0) / res)), int(math.ceil((y1 - y0) / res)))
    tex = np.empty((frame.rows, frame.cols, 3), dtype=np.uint8)
    tex[:] = OUTSIDE
    inside = np.array([[x_min, y_min], [x_max, y_min], [x_max, y_max], [x_min, y_max]])
    cv2.fillConvexPoly(tex, frame.to_fixed(inside), ASPHALT, cv2.LINE_8, _SHIFT)
    for ax, ay, bx, by in lines:
        poly = line_polygon((ax, ay), (bx, by), line_width)
        cv2.fillConvexPoly(tex, frame.to_fixed(poly), LINE_WHITE, cv2.LINE_AA, _SHIFT)
    tex.flags.writeable = False
    return tex, frame


def shrink_rectangles(corners: np.ndarray, amount: float) -> np.ndarray:
    """Rectangles (..., 4, 2) (corners in order around the rectangle) with each side moved inwards.

    Each side moves by ``amount`` times the half-pixel square's support along its normal, 0.5 (|n_x| + |n_y|) pixels:
    OpenCV's inclusive filler paints about that much beyond a polygon, so the shrunk rectangle comes out close to
    "pixels whose centre lies inside". Sides never cross: at least 0.01 px of each half-extent is kept.
    """
    c = np.asarray(corners, dtype=np.float64)
    centre = c.mean(axis=-2, keepdims=True)
    e1 = c[..., 1, :] - c[..., 0, :]
    e2 = c[..., 3, :] - c[..., 0, :]
    n1 = np.linalg.norm(e1, axis=-1, keepdims=True)
    n2 = np.linalg.norm(e2, axis=-1, keepdims=True)
    u, v = e1 / np.maximum(n1, 1e-12), e2 / np.maximum(n2, 1e-12)
    h = amount * 0.5 * (np.abs(u[..., :1]) + np.abs(u[..., 1:]))  # the same for both sides of a rectangle
    a = np.maximum(n1 / 2 - h, 0.01)[..., None, :]
    b = np.maximum(n2 / 2 - h, 0.01)[..., None, :]
    signs_u = np.array([-1.0, 1.0, 1.0, -1.0])[:, None]
    signs_v = np.array([-1.0, -1.0, 1.0, 1.0])[:, None]
    return centre + signs_u * a * u[..., None, :] + signs_v * b * v[..., None, :]


def split_box(box: Box, max_piece: float = _MAX_PIECE) -> list[tuple[Box, tuple[bool, bool, bool, bool]]]:
    """Cut a long box into a grid of pieces no longer than ``max_piece`` along either side.

    Returns (piece, open_sides) pairs; ``open_sides`` flags the sides, in ``footprint`` order (-y, +x, +y, -x of the
    box frame), that touch a neighbouring piece: those faces are hidden and never drawn.
    """
    nx = max(1, int(math.ceil(box.length / max_piece - 1e-9)))
    ny = max(1, int(math.ceil(box.width / max_piece - 1e-9)))
    if nx == 1 and ny == 1:
        return [(box, (False, False, False, False))]
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    pl, pw = box.length / nx, box.width / ny
    out = []
    for ix in range(nx):
        for iy in range(ny):
            u = -box.length / 2 + (ix + 0.5) * pl
            v = -box.width / 2 + (iy + 0.5) * pw
            piece = Box(
                box.x + u * c - v * s, box.y + u * s + v * c, box.yaw, pl, pw, box.height, box.color, box.kind
            )
            out.append((piece, (iy > 0, ix < nx - 1, iy < ny - 1, ix > 0)))
    return out


def _prism_faces(k: int) -> np.ndarray:
    """Vertex indices (top quads + k, 4) of a k-gon prism with bottom vertices 0..k-1 and top k..2k-1 (CCW).

    The top polygon is split into quads (k = 4: one quad, k = 8: three), then come the k side quads, side i from
    vertex i to i + 1. The bottom is never seen (it lies on the ground) and is left out.
    """
    sides = [[i, (i + 1) % k, k + (i + 1) % k, k + i] for i in range(k)]
    if k == 4:
        tops = [[4, 5, 6, 7]]
    elif k == 8:
        tops = [[8, 9, 10, 11], [8, 11, 12, 15], [12, 13, 14, 15]]
    else:
        raise ValueError(f"Unsupported prism with {k} sides.")
    # Tops first: faces of one object are drawn in this order, and a roof at about the camera's height is a sliver
    # whose rim (the filler is inclusive) should not paint over the side face below it.
    return np.array(tops + sides, dtype=np.int64)


_BOX_FACES = _prism_faces(4)
_OCT_FACES = _prism_faces(8)


def _face_normals(verts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit outward normals (..., F, 3) of planar faces given vertices (..., V, 3) with CCW-from-outside winding."""
    a = verts[..., faces[:, 0], :]
    b = verts[..., faces[:, 1], :]
    c = verts[..., faces[:, 2], :]
    n = np.cross(b - a, c - a)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def _pedestrian_template() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Pedestrian geometry relative to its ground position: body and head octagonal prisms.

    Returns vertices (32, 3), faces (22, 4) indexing them, face normals (22, 3), shaded face colours (22, 3) and the
    part of each face (22,): 0 body, 1 head.
    """
    ang = (np.arange(8) + 0.5) * (math.pi / 4)
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    z_neck = _PED_BODY_TOP * PEDESTRIAN_HEIGHT
    parts = []
    for radius, z0, z1 in (
        (PEDESTRIAN_RADIUS, 0.0, z_neck),
        (_PED_HEAD_RADIUS * PEDESTRIAN_RADIUS, z_neck, PEDESTRIAN_HEIGHT),
    ):
        bottom = np.c_[radius * ring, np.full(8, z0)]
        top = np.c_[radius * ring, np.full(8, z1)]
        parts.append(np.concatenate([bottom, top]))
    verts = np.concatenate(parts)
    faces = np.concatenate([_OCT_FACES, _OCT_FACES + 16])
    normals = _face_normals(verts, faces)
    part = np.repeat([0, 1], len(_OCT_FACES))
    base = np.where(part[:, None] == 0, np.array(PED_CLOTHES), np.array(PED_SKIN))
    return verts, faces, normals, shaded_colours(base, normals), part


@dataclass
class _Camera:
    """Everything about one rig camera that does not change from frame to frame."""

    spec: CameraSpec
    k: np.ndarray
    horizon_row: int
    """First image row that sees the ground; rows above it are sky."""
    ground_ego: np.ndarray
    """float32 (H - horizon_row, W, 2) ego-frame ground point of each ground pixel."""
    sky: np.ndarray
    """uint8 (horizon_row, W, 3) sky band."""
    xn: np.ndarray
    """(W,) normalised image x ((u - cx) / fx) of the pixel centres."""
    yn: np.ndarray
    """(H,) normalised image y of the pixel centres."""


@lru_cache(maxsize=32)
def _make_camera(spec: CameraSpec, w: int, h: int) -> _Camera:
    """The per-camera constants. They depend on the camera and the image size only, so renderers share them (cached,
    read-only)."""
    if spec.position[2] <= 0:
        raise ValueError(f"Camera {spec.name!r} must be above the ground, got z = {spec.position[2]}.")
    k = spec.intrinsics(w, h)
    ground = ground_ray_z(spec, w, h) < 0.0
    # CameraSpec has no roll, so whether a pixel sees the ground depends on its row only, and the ground rows are
    # the bottom ones (the camera's down axis points down for any pitch within +-90 degrees).
    rows = ground.any(axis=1)
    horizon_row = int(np.argmax(rows)) if rows.any() else h
    if not (np.array_equal(rows, ground.all(axis=1)) and rows[horizon_row:].all()):
        raise ValueError(
            f"Camera {spec.name!r}: the horizon is not a row boundary; only roll-free rigs work."
        )
    # Sky: from the horizon colour at the horizon to the zenith colour straight up, by ray elevation.
    rot = spec.rotation_cam_to_ego()
    v = np.arange(horizon_row) + 0.5
    dirs = rot @ np.linalg.inv(k) @ np.stack([np.full_like(v, w / 2.0), v, np.ones_like(v)])
    elev = np.clip(dirs[2] / np.linalg.norm(dirs, axis=0), 0.0, 1.0) ** 0.6
    band = (1.0 - elev)[:, None] * np.array(SKY_HORIZON) + elev[:, None] * np.array(SKY_ZENITH)
    sky = np.repeat(np.rint(band).astype(np.uint8)[:, None, :], w, axis=1)
    cam = _Camera(
        spec=spec,
        k=k,
        horizon_row=horizon_row,
        ground_ego=np.ascontiguousarray(pixel_ground_points(spec, w, h)[horizon_row:], dtype=np.float32),
        sky=np.ascontiguousarray(sky),
        xn=((np.arange(w) + 0.5 - k[0, 2]) / k[0, 0]).astype(np.float32),
        yn=((np.arange(h) + 0.5 - k[1, 2]) / k[1, 1]).astype(np.float32),
    )
    for a in (cam.k, cam.ground_ego, cam.sky, cam.xn, cam.yn):
        a.flags.writeable = False
    return cam


class SceneRenderer:
    """Renders one static ``Scene`` (plus the ego pose and pedestrians of each frame) for the rig and the BEV.

    Everything that depends only on the scene and the rig is built once here: the ground texture, the prism
    vertices, faces, normals and shaded colours of all boxes, each camera's horizon row, sky band and ground points.
    A renderer is tied to its scene: make a new one when the scene changes. Not thread-safe (it reuses frame
    buffers).
    """

    def __init__(
        self,
        scene: Scene,
        image_size: tuple[int, int] | int = (128, 128),
        rig: tuple[CameraSpec, ...] = DEFAULT_RIG,
        bev: BevSpec | None = None,
        ego_params: VehicleParams = _DEFAULT_EGO,
        *,
        max_range: float = DEFAULT_MAX_RANGE,
        ground_resolution: float = GROUND_RESOLUTION,
    ) -> None:
        """
        Args:
            scene: the static world.
            image_size: (height, width) of every camera image, pixels (an int means a square image).
            rig: the cameras, in output order.
            bev: grid of ``render_bev``; ``BevSpec()`` by default.
            ego_params: the ego's size (BEV ego footprint and top view).
            max_range: objects farther than this from a camera (2D footprint distance) are not drawn in it, m.
            ground_resolution: metres per pixel of the ground texture.
        """
        self.scene = scene
        if isinstance(image_size, int):  # a square image
            image_size = (image_size, image_size)
        self.height, self.width = int(image_size[0]), int(image_size[1])
        self.rig = tuple(rig)
        self.camera_names = tuple(c.name for c in self.rig)
        self.bev_spec = bev if bev is not None else BevSpec()
        self.ego_params = ego_params
        self.max_range = float(max_range)
        self._ground, self._ground_frame = paint_ground(scene, ground_resolution)
        self._ground_from_world = self._ground_frame.world_to_pixel()
        self._cams = [_make_camera(c, self.width, self.height) for c in self.rig]
        ext = np.stack([c.extrinsics() for c in self.rig])
        self._rot_ce = ext[:, :3, :3]
        self._pos_ce = ext[:, :3, 3]
        k = np.stack([c.k for c in self._cams])
        self._focal = k[:, [0, 1], [0, 1]]  # (C, 2) fx, fy
        # (C, 2) principal point in OpenCV's drawing coordinates, where pixel centres are at integers.
        self._centre = k[:, [0, 1], [2, 2]] - 0.5
        self._cam_cols = self._camera_columns(k)
        self._build_boxes()
        self._build_pedestrian_template()
        self._ped_capacity = -1
        self._ensure_capacity(8)
        self._build_bev()
        self._top_cache: dict[int, np.ndarray] = {}

    # ------------------------------------------------------------------------------------------------ set-up
    def _camera_columns(self, k: np.ndarray) -> np.ndarray:
        """Per camera, the affine map (C, 4, _NCOL) from camera-frame (x, y, z, 1) to the per-vertex quantities of a
        frame: x, y, z; u and v times z in OpenCV fixed point; and the signed distances to the five planes of the view
        frustum (near, right, left, bottom, top), negative outside.

        The frustum is one pixel wider than the image on each side: OpenCV's filler covers pixels whose centre is up
        to about half a pixel outside a polygon.
        """
        cols = np.zeros((len(k), 4, _NCOL))
        tan_x = (self.width / 2.0 + 1.0) / k[:, 0, 0]
        tan_y = (self.height / 2.0 + 1.0) / k[:, 1, 1]
        cols[:, 0, 0] = cols[:, 1, 1] = cols[:, 2, 2] = 1.0
        cols[:, 0, 3] = self._focal[:, 0] * _ONE
        cols[:, 2, 3] = self._centre[:, 0] * _ONE
        cols[:, 1, 4] = self._focal[:, 1] * _ONE
        cols[:, 2, 4] = self._centre[:, 1] * _ONE
        cols[:, 2, 5], cols[:, 3, 5] = 1.0, -NEAR_PLANE
        cols[:, 0, 6], cols[:, 2, 6] = -1.0, tan_x
        cols[:, 0, 7], cols[:, 2, 7] = 1.0, tan_x
        cols[:, 1, 8], cols[:, 2, 8] = -1.0, tan_y
        cols[:, 1, 9], cols[:, 2, 9] = 1.0, tan_y
        return cols

    def _build_boxes(self) -> None:
        pieces = [p for b in self.scene.boxes for p in split_box(b)]
        n = len(pieces)
        geo = np.array(
            [(b.x, b.y, b.yaw, b.length / 2.0, b.width / 2.0, b.height) for b, _ in pieces]
        ).reshape(-1, 6)
        colour = np.array([b.color for b, _ in pieces], dtype=np.float64).reshape(-1, 3)
        # Faces to draw: the top always, the sides unless they touch a neighbouring piece (footprint side order).
        drawn = np.c_[np.ones(n, dtype=bool), ~np.array([o for _, o in pieces], dtype=bool).reshape(-1, 4)]
        cos, sin = np.cos(geo[:, 2]), np.sin(geo[:, 2])
        # Footprint corners counter-clockwise from rear-right, as vehicle.footprint, for all pieces at once.
        lx = np.array([-1.0, 1.0, 1.0, -1.0]) * geo[:, 3:4]
        ly = np.array([-1.0, -1.0, 1.0, 1.0]) * geo[:, 4:5]
        verts = np.zeros((n, 8, 3))
        verts[:, :4, 0] = verts[:, 4:, 0] = geo[:, 0:1] + lx * cos[:, None] - ly * sin[:, None]
        verts[:, :4, 1] = verts[:, 4:, 1] = geo[:, 1:2] + lx * sin[:, None] + ly * cos[:, None]
        verts[:, 4:, 2] = geo[:, 5:6]
        self._box_verts = verts.reshape(-1, 3)
        faces = _BOX_FACES[None] + 8 * np.arange(n)[:, None, None]  # (n, 5, 4)
        self._box_faces = faces[drawn].reshape(-1, 4)
        self._box_face_obj = np.broadcast_to(np.arange(n)[:, None], drawn.shape)[drawn]
        self._box_normals = _face_normals(self._box_verts, self._box_faces) if n else np.zeros((0, 3))
        # A face is visible from camera position c when n . c > n . v0 (c on its outer side).
        self._box_offsets = np.einsum("fj,fj->f", self._box_normals, self._box_verts[self._box_faces[:, 0]])
        self._box_colours = shaded_colours(colour[self._box_face_obj], self._box_normals)
        self._box_centre = geo[:, :2]
        self._box_cos = cos
        self._box_sin = sin
        self._box_half = geo[:, 3:5]

    def _build_pedestrian_template(self) -> None:
        verts, faces, normals, colours, part = _pedestrian_template()
        self._ped_verts = verts
        self._ped_faces = faces
        self._ped_normals = normals
        self._ped_colours = colours
        self._ped_part = part
        self._ped_offsets = np.einsum("fj,fj->f", normals, verts[faces[:, 0]])

    def _ensure_capacity(self, m: int) -> None:
        """Size the frame buffers (boxes followed by ``m`` pedestrian slots) so a frame never concatenates arrays."""
        if m <= self._ped_capacity:
            return
        cap = max(m, 2 * self._ped_capacity, 8)
        nv, nf = len(self._ped_verts), len(self._ped_faces)
        nbv, nbo = len(self._box_verts), len(self._box_centre)
        slots = np.arange(cap)
        self._verts = np.concatenate([self._box_verts, np.zeros((cap * nv, 3))])
        self._faces = np.concatenate(
            [self._box_faces, (self._ped_faces[None] + (nbv + nv * slots)[:, None, None]).reshape(-1, 4)]
        )
        # Objects: box pieces first, then the body (2 i) and head (2 i + 1) of pedestrian slot i.
        self._face_obj = np.concatenate(
            [self._box_face_obj, (nbo + 2 * slots[:, None] + self._ped_part[None]).reshape(-1)]
        )
        self._normals = np.concatenate([self._box_normals, np.tile(self._ped_normals, (cap, 1))])
        self._offsets = np.concatenate([self._box_offsets, np.zeros(cap * nf)])
        self._colours = np.concatenate([self._box_colours, np.tile(self._ped_colours, (cap, 1))])
        self._face_cols = [np.ascontiguousarray(self._faces[:, j]) for j in range(4)]
        self._ped_capacity = cap

    def _frame_geometry(self, peds: np.ndarray) -> tuple[int, int]:
        """Write the pedestrians into the frame buffers; returns the numbers of live vertices and faces."""
        m = len(peds)
        nbv, nbf = len(self._box_verts), len(self._box_faces)
        if m == 0:
            return nbv, nbf
        self._ensure_capacity(m)
        nv, nf = len(self._ped_verts), len(self._ped_faces)
        block = self._verts[nbv : nbv + m * nv].reshape(m, nv, 3)
        block[:] = self._ped_verts
        block[..., :2] += peds[:, None, :]
        # n . (v + p) = n . v + n_xy . p_xy for the translated prisms.
        off = self._offsets[nbf : nbf + m * nf].reshape(m, nf)
        np.add(self._ped_offsets[None], peds @ self._ped_normals[:, :2].T, out=off)
        return nbv + m * nv, nbf + m * nf

    def _object_distances(self, cam_xy: np.ndarray, peds: np.ndarray) -> np.ndarray:
        """2D distance (C, objects) from each camera to the footprint of each box piece and pedestrian part."""
        dx = cam_xy[:, 0:1] - self._box_centre[:, 0]
        dy = cam_xy[:, 1:2] - self._box_centre[:, 1]
        ex = np.abs(dx * self._box_cos + dy * self._box_sin) - self._box_half[:, 0]
        ey = np.abs(dy * self._box_cos - dx * self._box_sin) - self._box_half[:, 1]
        dist = np.hypot(np.maximum(ex, 0.0), np.maximum(ey, 0.0))
        if len(peds) == 0:
            return dist
        body = np.maximum(
            np.hypot(cam_xy[:, 0:1] - peds[:, 0], cam_xy[:, 1:2] - peds[:, 1]) - PEDESTRIAN_RADIUS, 0.0
        )
        # The head sits on the body: draw it just after the body so that it covers the body's top seen from above.
        ped = np.stack([body, body - 1e-3], axis=-1).reshape(len(cam_xy), -1)
        return np.concatenate([dist, ped], axis=1)

    def _build_bev(self) -> None:
        spec = self.bev_spec
        self._bev_shape = spec.shape
        boxes = [b for b in self.scene.boxes if b.kind in (KIND_VEHICLE, KIND_OBSTACLE)]
        self._bev_fp = np.array([footprint(b.x, b.y, b.yaw, b.length, b.width) for b in boxes]).reshape(
            -1, 4, 2
        )
        self._bev_centre = np.array([(b.x, b.y) for b in boxes]).reshape(-1, 2)
        self._bev_radius = np.array([math.hypot(b.length, b.width) / 2.0 for b in boxes])
        vehicle, obstacle = BEV_CLASSES.index("vehicle"), BEV_CLASSES.index("obstacle")
        self._bev_channel = np.array(
            [vehicle if b.kind == KIND_VEHICLE else obstacle for b in boxes], dtype=np.int64
        )
        t = self.scene.target
        self._bev_target = footprint(t.x, t.y, t.yaw, t.length, t.width)
        self._bev_target_radius = math.hypot(t.length, t.width) / 2.0
        # Grid half-diagonal plus a cell: shapes whose bounding circle stays beyond it cannot touch the grid.
        self._bev_reach = math.hypot(
            max(abs(spec.x_min), abs(spec.x_max)), max(abs(spec.y_min), abs(spec.y_max))
        )
        self._bev_reach += spec.resolution
        ego = np.zeros(self._bev_shape, dtype=np.uint8)
        p = self.ego_params
        cv2.fillConvexPoly(
            ego, self._bev_fixed(footprint(0.0, 0.0, 0.0, p.length, p.width)), 1, cv2.LINE_8, _SHIFT
        )
        self._bev_ego = ego

    def _bev_fixed(self, xy_ego: np.ndarray, rect: bool = True) -> np.ndarray:
        """Ego-frame points (..., 2) to fixed-point BEV raster coordinates (col = y side, row = x side).

        With ``rect`` the input is rectangles (..., 4, 2), shrunk so that OpenCV's filler (which also paints cells
        whose centre is up to about half a cell outside) sets the cells whose centre the rectangle covers.
        """
        s = self.bev_spec
        col = (xy_ego[..., 1] - s.y_min) / s.resolution - 0.5
        row = (xy_ego[..., 0] - s.x_min) / s.resolution - 0.5
        pts = np.stack([col, row], axis=-1)
        if rect:
            pts = shrink_rectangles(pts, _BEV_SHRINK)
        return np.rint(pts * _ONE).astype(np.int32)

    # ------------------------------------------------------------------------------------------------ cameras
    def render_cameras(
        self,
        ego_pose: tuple[float, float, float],
        pedestrians_xy: np.ndarray,
        depth: bool = False,
    ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray] | None]:
        """Render every rig camera.

        Args:
            ego_pose: (x, y, yaw) of the ego body centre in the world frame.
            pedestrians_xy: (M, 2) world positions of the active pedestrians (M may be 0).
            depth: also return z-depth images.

        Returns:
            pixels: name -> uint8 (H, W, 3) RGB, a new array per call.
            depth: name -> float32 (H, W) z-depth along the optical axis in metres, ``MAX_DEPTH`` (1000) for the sky
                and capped there; None unless ``depth``. It is the depth of the very surface drawn in ``pixels``.
        """
        peds = np.asarray(pedestrians_xy, dtype=np.float64).reshape(-1, 2)
        x, y, yaw = float(ego_pose[0]), float(ego_pose[1]), float(ego_pose[2])
        c, s = math.cos(yaw), math.sin(yaw)
        rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        rot = rz @ self._rot_ce  # (C, 3, 3) camera -> world
        pos = self._pos_ce @ rz.T + np.array([x, y, 0.0])  # (C, 3) camera centres in the world
        nv, nf = self._frame_geometry(peds)
        verts, faces = self._verts[:nv], self._faces[:nf]
        n_cam = len(self._cams)
        # One product takes every vertex to every camera's quantities: p_cam = (p - pos) R, then the affine columns.
        lin = np.einsum("cij,cjk->cik", rot, self._cam_cols[:, :3])  # (C, 3, K)
        off = self._cam_cols[:, 3] - np.einsum("cj,cjk->ck", pos, lin)  # (C, K)
        q = (verts @ lin.transpose(1, 0, 2).reshape(3, -1)).reshape(nv, n_cam, _NCOL) + off  # (V, C, K)
        # Outcodes (Cohen-Sutherland), one bit per frustum plane (bit 0: near). A convex face is outside the view
        # when all its vertices share a bit; it needs near clipping when any has bit 0.
        code = np.packbits(q[..., 5:] < 0.0, axis=-1, bitorder="little")[..., 0]  # (V, C)
        f0, f1, f2, f3 = (
            self._face_cols[0][:nf],
            self._face_cols[1][:nf],
            self._face_cols[2][:nf],
            self._face_cols[3][:nf],
        )
        c0, c1, c2, c3 = code[f0], code[f1], code[f2], code[f3]  # (F, C)
        inside = (c0 & c1 & c2 & c3) == 0
        clip = ((c0 | c1 | c2 | c3) & 1).astype(bool)
        # Pixel coordinates (fixed point) of every vertex; vertices behind the near plane are only used by faces that
        # get clipped and re-projected.
        uv = q[..., 3:5] / np.maximum(q[..., 2:3], NEAR_PLANE)
        fixed = np.rint(uv).astype(np.int32)  # (V, C, 2)
        # Faces seen almost edge-on (a car roof at the camera's height) project to slivers far thinner than a pixel,
        # which the inclusive filler would still paint a pixel wide: skip faces under MIN_FACE_AREA square pixels.
        # The area of a quad is half the cross product of its diagonals.
        d1, d2 = uv[f2] - uv[f0], uv[f3] - uv[f1]
        big = np.abs(d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]) >= (2.0 * MIN_FACE_AREA * _ONE * _ONE)
        facing = self._normals[:nf] @ pos.T > self._offsets[:nf, None]  # back-face culling, (F, C)
        dist = self._object_distances(pos[:, :2], peds).T[self._face_obj[:nf]]  # (F, C) painter's sort key
        keep = facing & inside & (dist < self.max_range) & (big | clip)
        # Far to near per camera; culled faces sort to the end.
        order = np.argsort(np.where(keep, -dist, np.inf), axis=0, kind="stable")
        counts = keep.sum(axis=0).tolist()
        # Ground: every camera's ground pixels have fixed ego-frame ground points; one affine map (the same for all
        # cameras) takes them to texture coordinates, and remap samples the texture there.
        tex = (self._ground_from_world @ np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]]))[:2]
        pixels: dict[str, np.ndarray] = {}
        depths: dict[str, np.ndarray] | None = {} if depth else None
        for ci, cam in enumerate(self._cams):
            img = np.empty((self.height, self.width, 3), dtype=np.uint8)
            h0 = cam.horizon_row
            img[:h0] = cam.sky
            if h0 < self.height:
                cv2.remap(
                    self._ground,
                    cv2.transform(cam.ground_ego, tex),
                    None,
                    cv2.INTER_LINEAR,
                    dst=img[h0:],
                    borderMode=cv2.BORDER_CONSTANT,
                    borderValue=OUTSIDE,
                )
            fidx = order[: counts[ci], ci]
            ids = np.zeros((self.height, self.width), dtype=np.int32) if depth else None
            self._fill_faces(
                img, ids, ci, fixed[faces[fidx], ci], self._colours[fidx], clip[fidx, ci], fidx, q
            )
            pixels[cam.spec.name] = img
            if depths is not None:
                depths[cam.spec.name] = self._depth_image(cam, ids, fidx, q[:, ci, :3], rot[ci], pos[ci])
        return pixels, depths

    def _fill_faces(
        self,
        img: np.ndarray,
        ids: np.ndarray | None,
        ci: int,
        polys: np.ndarray,
        colours: np.ndarray,
        clip: np.ndarray,
        fidx: np.ndarray,
        q: np.ndarray,
    ) -> None:
        """Fill faces in the given order (painter's): ``polys`` (F, 4, 2) fixed-point pixels, ``colours`` (F, 3),
        ``clip`` (F,) faces crossing the near plane, ``fidx`` (F,) their face indices, ``q`` (V, C, K) the frame's
        per-vertex quantities (camera-frame x, y, z first). ``ids`` (if given) receives 1 + the position in the list.
        """
        # Faces crossing the near plane (few) are clipped and re-projected first; a clipped-away face becomes None.
        todo: list[np.ndarray | None] = list(polys)
        if clip.any():
            fx, fy = self._focal[ci]
            cx, cy = self._centre[ci]
            for i in np.flatnonzero(clip).tolist():
                cq = clip_polygon_near(q[self._faces[fidx[i]], ci, :3])
                if len(cq) < 3:
                    todo[i] = None
                    continue
                uv = np.stack([cq[:, 0] / cq[:, 2] * fx + cx, cq[:, 1] / cq[:, 2] * fy + cy], axis=1)
                todo[i] = np.rint(uv * _ONE).astype(np.int32)
        fill = cv2.fillConvexPoly
        line8 = cv2.LINE_8
        if ids is None:
            for poly, col in zip(todo, colours.tolist(), strict=True):
                if poly is not None:
                    fill(img, poly, col, line8, _SHIFT)
        else:
            for i, (poly, col) in enumerate(zip(todo, colours.tolist(), strict=True)):
                if poly is not None:
                    fill(img, poly, col, line8, _SHIFT)
                    fill(ids, poly, i + 1, line8, _SHIFT)

    def _depth_image(
        self,
        cam: _Camera,
        ids: np.ndarray,
        fidx: np.ndarray,
        pc: np.ndarray,
        rot: np.ndarray,
        pos: np.ndarray,
    ) -> np.ndarray:
        """z-depth (H, W) float32 of what ``_fill_faces`` drew: the plane of the face in ``ids`` (0: the ground).

        A plane n . p = d (camera frame) meets the ray p = z (xn, yn, 1) at 1/z = (n_x xn + n_y yn + n_z) / d, an
        affine function of the pixel, so one table lookup per pixel and a few array operations give the depth.
        """
        fv = pc[self._faces[fidx]]  # (F, 4, 3)
        n_c = self._normals[fidx] @ rot  # R^T n for each face
        table = np.empty((len(fidx) + 1, 5), dtype=np.float32)
        # Row 0: the ground z = 0, i.e. n = R^T e_z and d = -camera height. Sky pixels get 1/z <= 0.
        g = rot[2]
        table[0] = (g[0] / -pos[2], g[1] / -pos[2], g[2] / -pos[2], NEAR_PLANE, MAX_DEPTH)
        table[1:, :3] = n_c / np.einsum("fj,fj->f", n_c, fv[:, 0])[:, None]
        # Rim pixels may lie just off their face (the filler is inclusive): keep them within the face's z range.
        table[1:, 3] = np.maximum(fv[..., 2].min(axis=1), NEAR_PLANE)
        table[1:, 4] = np.clip(fv[..., 2].max(axis=1), NEAR_PLANE, MAX_DEPTH)
        t = np.take(table, ids, axis=0)  # (H, W, 5); much faster than table[ids]
        inv = t[..., 0] * cam.xn[None, :] + t[..., 1] * cam.yn[:, None] + t[..., 2]
        # Floor 1/z a little below 1/MAX_DEPTH so that the sky (1/z <= 0) comes out as exactly MAX_DEPTH after the clip.
        z = np.reciprocal(np.maximum(inv, np.float32(0.999 / MAX_DEPTH)), out=inv)
        return np.clip(z, t[..., 3], t[..., 4], out=z)

    # ------------------------------------------------------------------------------------------------ BEV
    def render_bev(self, ego_pose: tuple[float, float, float], pedestrians_xy: np.ndarray) -> np.ndarray:
        """Ground-truth BEV raster around the ego.

        Args:
            ego_pose: (x, y, yaw) of the ego body centre in the world frame.
            pedestrians_xy: (M, 2) world positions of the active pedestrians.

        Returns:
            uint8 (len(BEV_CLASSES), rows, cols) binary masks (0/1) in the ``BevSpec`` convention (row index grows
            with ego x, column with ego y): ego footprint, parked vehicles, pedestrian discs of
            ``PEDESTRIAN_RADIUS``, the target slot rectangle, obstacles (walls, kerbs, planters). A cell is set
            when the shape covers its centre, to within a cell on the boundary (shapes are shrunk before filling to
            cancel OpenCV's inclusive overdraw, so areas are unbiased).
        """
        x, y, yaw = float(ego_pose[0]), float(ego_pose[1]), float(ego_pose[2])
        c, s = math.cos(yaw), math.sin(yaw)
        rot = np.array([[c, s], [-s, c]])  # world -> ego for row vectors: (p - t) @ rot.T
        origin = np.array([x, y])
        bev = np.zeros((len(BEV_CLASSES), *self._bev_shape), dtype=np.uint8)
        bev[BEV_CLASSES.index("ego")] = self._bev_ego
        line8 = cv2.LINE_8
        if len(self._bev_fp):
            near = np.hypot(*(self._bev_centre - origin).T) - self._bev_radius < self._bev_reach
            idx = np.flatnonzero(near)
            if len(idx):
                pts = self._bev_fixed((self._bev_fp[idx] - origin) @ rot.T)
                for poly, ch in zip(pts, self._bev_channel[idx].tolist(), strict=True):
                    cv2.fillConvexPoly(bev[ch], poly, 1, line8, _SHIFT)
        t = self.scene.target
        if math.hypot(t.x - x, t.y - y) - self._bev_target_radius < self._bev_reach:
            cv2.fillConvexPoly(
                bev[BEV_CLASSES.index("target")],
                self._bev_fixed((self._bev_target - origin) @ rot.T),
                1,
                line8,
                _SHIFT,
            )
        peds = np.asarray(pedestrians_xy, dtype=np.float64).reshape(-1, 2)
        if len(peds):
            centres = self._bev_fixed((peds - origin) @ rot.T, rect=False).tolist()
            radius = int(round((PEDESTRIAN_RADIUS / self.bev_spec.resolution - _BEV_CIRCLE_SHRINK) * _ONE))
            channel = bev[BEV_CLASSES.index("pedestrian")]
            for cpt in centres:
                cv2.circle(channel, cpt, radius, 1, -1, line8, _SHIFT)
        return bev

    # ------------------------------------------------------------------------------------------------ top view
    def render_top_view(
        self,
        ego_pose: tuple[float, float, float],
        ego_steer: float,
        pedestrians_xy: np.ndarray,
        size: int = 512,
        extra_text: list[str] | None = None,
        window: float | None = 30.0,
    ) -> np.ndarray:
        """A north-up top-down picture for ``env.render()``.

        Args:
            ego_pose: (x, y, yaw) of the ego body centre in the world frame.
            ego_steer: road-wheel angle (rad, positive left), drawn on the front wheels.
            pedestrians_xy: (M, 2) world positions of the active pedestrians.
            size: side of the square output, pixels.
            extra_text: lines written in the top-left corner.
            window: side of the square world window around the ego, m (kept inside the map where the map is larger);
                None shows the whole map, letterboxed.

        Returns:
            uint8 (size, size, 3) RGB.
        """
        x, y, yaw = float(ego_pose[0]), float(ego_pose[1]), float(ego_pose[2])
        frame = self.top_view_frame((x, y), size, window)
        # Texture pixel -> view pixel, an affine map: view <- world <- texture.
        tex_to_view = frame.world_to_pixel() @ np.linalg.inv(self._ground_from_world)
        if window is None:
            # The whole map does not move: shrink the texture with area averaging once per size and keep it.
            if size not in self._top_cache:
                scale = self._ground_frame.res / frame.res
                small = cv2.resize(self._ground, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
                m = tex_to_view @ np.diag([1.0 / scale, 1.0 / scale, 1.0])
                self._top_cache[size] = cv2.warpAffine(
                    small, m[:2], (size, size), flags=cv2.INTER_LINEAR, borderValue=OUTSIDE
                )
            img = self._top_cache[size].copy()
        else:
            img = cv2.warpAffine(
                self._ground, tex_to_view[:2], (size, size), flags=cv2.INTER_LINEAR, borderValue=OUTSIDE
            )
        aa = cv2.LINE_AA
        for b in self.scene.boxes:
            poly = frame.to_fixed(footprint(b.x, b.y, b.yaw, b.length, b.width))
            cv2.fillConvexPoly(img, poly, b.color, aa, _SHIFT)
            cv2.polylines(img, [poly], True, (30, 30, 30), 1, aa, _SHIFT)
        peds = np.asarray(pedestrians_xy, dtype=np.float64).reshape(-1, 2)
        r_px = max(2, int(round(PEDESTRIAN_RADIUS / frame.res)))
        for p in frame.to_fixed(peds).tolist():
            cv2.circle(img, p, r_px << _SHIFT, PED_CLOTHES, -1, aa, _SHIFT)
            cv2.circle(img, p, r_px << _SHIFT, PED_SKIN, max(1, r_px // 3), aa, _SHIFT)
        self._draw_ego(img, frame, x, y, yaw, ego_steer)
        scale = max(0.3, 0.42 * size / 512)  # about 70 characters per line at any size
        step = int(round(40 * scale))
        for i, text in enumerate(extra_text or []):
            org = (6, step + step * i)
            cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 3, aa)
            cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1, aa)
        return img

    def top_view_frame(
        self, ego_xy: tuple[float, float], size: int = 512, window: float | None = 30.0
    ) -> GroundFrame:
        """The world -> pixel frame of the top view: a ``window`` m square around the ego kept inside the map
        (centred where the map is smaller), or the whole map when ``window`` is None. Overlays (paths, predicted
        trajectories) drawn with this frame line up with ``render_top_view``."""
        bx0, by0, bx1, by1 = self.scene.bounds
        if window is None:
            side = max(bx1 - bx0, by1 - by0) + 2.0
            cx, cy = (bx0 + bx1) / 2.0, (by0 + by1) / 2.0
        else:
            side = float(window)
            cx = _clamp_centre(float(ego_xy[0]), bx0 - 1.0, bx1 + 1.0, side)
            cy = _clamp_centre(float(ego_xy[1]), by0 - 1.0, by1 + 1.0, side)
        return GroundFrame(cx - side / 2.0, cy + side / 2.0, side / size, size, size)

    def _draw_ego(
        self, img: np.ndarray, frame: GroundFrame, x: float, y: float, yaw: float, steer: float
    ) -> None:
        """Ego body in ``EGO_COLOUR`` with a white arrow along its heading and its front wheels turned by ``steer``."""
        p = self.ego_params
        aa = cv2.LINE_AA
        c, s = math.cos(yaw), math.sin(yaw)
        rot = np.array([[c, -s], [s, c]])
        origin = np.array([x, y])
        body = frame.to_fixed(footprint(x, y, yaw, p.length, p.width))
        cv2.fillConvexPoly(img, body, EGO_COLOUR, aa, _SHIFT)
        cv2.polylines(img, [body], True, (255, 255, 255), 1, aa, _SHIFT)
        # Wheels on top of the body (a see-through top view), the front pair turned by the road-wheel angle.
        wheel_l, wheel_w = 0.7, 0.25
        half_track = p.width / 2.0 - 0.2
        axle = p.wheelbase / 2.0
        for ax, wheel_yaw in ((-axle, 0.0), (axle, steer)):
            for side in (-half_track, half_track):
                centre = rot @ np.array([ax, side]) + origin
                wheel = footprint(centre[0], centre[1], yaw + wheel_yaw, wheel_l, wheel_w)
                cv2.fillConvexPoly(img, frame.to_fixed(wheel), (20, 20, 20), aa, _SHIFT)
        hl, hw = p.length / 2.0, p.width / 2.0
        arrow = np.array([[hl - 0.2, 0.0], [hl - 1.3, 0.55 * hw], [hl - 1.3, -0.55 * hw]]) @ rot.T + origin
        cv2.fillConvexPoly(img, frame.to_fixed(arrow), (255, 255, 255), aa, _SHIFT)


def _clamp_centre(c: float, lo: float, hi: float, side: float) -> float:
    """Centre of a window of ``side`` around ``c`` moved to stay within [lo, hi] (centred if [lo, hi] is smaller)."""
    if hi - lo <= side:
        return (lo + hi) / 2.0
    return min(max(c, lo + side / 2.0), hi - side / 2.0)
