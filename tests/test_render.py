"""The renderer: camera geometry against rig.py, depth, painter's order against a ray caster, the BEV raster."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gym_parking.layout import (
    KIND_OBSTACLE,
    KIND_VEHICLE,
    Box,
    LayoutOptions,
    Scene,
    Slot,
    make_scene,
    sample_start,
)
from gym_parking.pedestrians import PEDESTRIAN_RADIUS
from gym_parking.render import (
    MAX_DEPTH,
    NEAR_PLANE,
    PED_CLOTHES,
    PED_SKIN,
    SceneRenderer,
    camera_pose_world,
    clip_polygon_near,
    split_box,
)
from gym_parking.rig import BEV_CLASSES, CAMERA_NAMES, DEFAULT_RIG, BevSpec, project_ego_points
from gym_parking.vehicle import VehicleParams

H = W = 128
EGO = (12.0, 7.0, 0.7)
"""A non-trivial ego pose, so every check also exercises the world -> ego transform."""
RIG = {c.name: c for c in DEFAULT_RIG}
GREEN = (0, 200, 0)


def to_world(
    ego: tuple[float, float, float], x: float, y: float, yaw: float = 0.0
) -> tuple[float, float, float]:
    """World pose of an ego-frame pose."""
    c, s = math.cos(ego[2]), math.sin(ego[2])
    return ego[0] + c * x - s * y, ego[1] + s * x + c * y, ego[2] + yaw


def ego_box(ego, x, y, yaw, length, width, height, colour=GREEN, kind=KIND_VEHICLE) -> Box:
    wx, wy, wyaw = to_world(ego, x, y, yaw)
    return Box(wx, wy, wyaw, length, width, height, colour, kind)


def make_test_scene(boxes=(), lines=(), target: Slot | None = None, line_width: float = 0.15) -> Scene:
    """A hand-made scene around the origin; the default target slot is far away so its T is out of sight."""
    if target is None:
        target = Slot(0, -70.0, -70.0, 0.0, 5.5, 2.9)
    return Scene(
        "perpendicular",
        (-80.0, -80.0, 80.0, 80.0),
        [target],
        target,
        list(boxes),
        list(lines),
        line_width,
        [],
    )


def lift_to_ground(cam, uv: np.ndarray) -> np.ndarray:
    """Ego-frame ground points (N, 2) of pixel coordinates (N, 2), from rig.py's intrinsics and extrinsics only."""
    k = cam.intrinsics(W, H)
    t = cam.extrinsics()
    rays = np.c_[uv, np.ones(len(uv))] @ np.linalg.inv(k).T @ t[:3, :3].T
    s = -t[2, 3] / rays[:, 2]
    return t[:2, 3] + s[:, None] * rays[:, :2]


def pixel(img: np.ndarray, uv) -> np.ndarray:
    """The pixel containing the continuous point uv (pixel centres at integer + 0.5)."""
    return img[int(math.floor(uv[1])), int(math.floor(uv[0]))]


def is_green(p: np.ndarray) -> bool:
    r, g, b = (int(v) for v in p)
    return g > 60 and g > 2 * max(r, b)


def raycast_depth(scene: Scene, cam, ego_pose, width: int, height: int) -> np.ndarray:
    """Exact z-depth (H, W) by casting each pixel's ray against the ground and every box (slab test)."""
    rot, pos = camera_pose_world(cam, ego_pose)
    k = cam.intrinsics(width, height)
    u, v = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    d = (
        np.stack([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], np.ones_like(u)], -1).reshape(-1, 3)
        @ rot.T
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        best = np.where(d[:, 2] < 0, -pos[2] / d[:, 2], np.inf)
        for b in scene.boxes:
            c, s = math.cos(b.yaw), math.sin(b.yaw)
            o = pos - np.array([b.x, b.y, 0.0])
            o_l = np.array([c * o[0] + s * o[1], -s * o[0] + c * o[1], o[2]])
            d_l = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]], -1)
            lo = np.array([-b.length / 2, -b.width / 2, 0.0])
            hi = np.array([b.length / 2, b.width / 2, b.height])
            t1, t2 = (lo - o_l) / d_l, (hi - o_l) / d_l
            t_in = np.nanmax(np.minimum(t1, t2), axis=1)
            t_out = np.nanmin(np.maximum(t1, t2), axis=1)
            hit = (t_in <= t_out) & (t_in > NEAR_PLANE)
            best = np.where(hit & (t_in < best), t_in, best)
    return np.minimum(best, MAX_DEPTH).reshape(height, width)


@pytest.fixture(scope="module")
def lot() -> tuple[Scene, SceneRenderer, tuple[float, float, float], np.ndarray]:
    rng = np.random.default_rng(0)
    scene = make_scene(LayoutOptions(scenario="perpendicular", occupancy=(0.7, 0.7)), rng)
    pose = sample_start(scene, rng, VehicleParams())
    peds = np.array([[pose[0] + 4.0, pose[1] + 1.0], [pose[0] - 3.0, pose[1] - 1.5]])
    return scene, SceneRenderer(scene), pose, peds


# ---------------------------------------------------------------------------------------------------- basics
def test_shapes_dtypes_and_determinism(lot) -> None:
    scene, r, pose, peds = lot
    pixels, depth = r.render_cameras(pose, peds)
    assert depth is None
    assert tuple(pixels) == CAMERA_NAMES
    for img in pixels.values():
        assert img.shape == (H, W, 3) and img.dtype == np.uint8
    pixels2, depth2 = r.render_cameras(pose, peds, depth=True)
    for name in CAMERA_NAMES:
        # Depth on or off, and a second call: the very same pixels.
        np.testing.assert_array_equal(pixels[name], pixels2[name])
        assert depth2[name].shape == (H, W) and depth2[name].dtype == np.float32
        assert np.all(depth2[name] > 0) and np.all(depth2[name] <= MAX_DEPTH)
    again, depth3 = r.render_cameras(pose, peds, depth=True)
    for name in CAMERA_NAMES:
        np.testing.assert_array_equal(again[name], pixels[name])
        np.testing.assert_array_equal(depth3[name], depth2[name])
    # More pedestrians than the preallocated frame buffers hold, after fewer: same as a fresh renderer.
    crowd = np.array(pose[:2]) + np.random.default_rng(1).uniform(-8.0, 8.0, (12, 2))
    grown = r.render_cameras(pose, crowd)[0]
    fresh = SceneRenderer(scene).render_cameras(pose, crowd)[0]
    for name in CAMERA_NAMES:
        np.testing.assert_array_equal(grown[name], fresh[name])
    np.testing.assert_array_equal(r.render_cameras(pose, peds)[0]["front"], pixels["front"])
    # No pedestrians at all, and a non-square image size.
    r2 = SceneRenderer(scene, image_size=(96, 160))
    out, d = r2.render_cameras(pose, np.zeros((0, 2)), depth=True)
    assert all(v.shape == (96, 160, 3) for v in out.values()) and all(
        v.shape == (96, 160) for v in d.values()
    )


def test_sky_above_horizon_and_no_ego_body() -> None:
    r = SceneRenderer(make_test_scene())
    pixels, depth = r.render_cameras(EGO, np.zeros((0, 2)), depth=True)
    front = pixels["front"].astype(int)
    # The front camera looks level: the horizon is the middle row. Above it blue sky, below it grey asphalt.
    assert np.all(front[: H // 2, :, 2] > front[: H // 2, :, 0] + 30)
    assert np.all(depth["front"][: H // 2] == MAX_DEPTH)
    below = front[H // 2 + 4 :]
    assert np.all(np.abs(below - below[..., :1]) < 12)  # grey
    assert np.all(depth["front"][H // 2 + 1 :] < MAX_DEPTH)
    # The ego car is not drawn in its own cameras: the downward-looking side and rear cameras see only the ground
    # near the bottom of the image.
    for name in ("rear", "left", "right"):
        bottom = pixels[name][-10:].astype(int)
        assert np.all(np.abs(bottom - np.array((88, 88, 92))) < 6), name


# ---------------------------------------------------------------------------------------------------- geometry
@pytest.mark.parametrize(
    ("cam_name", "box", "corners"),
    [
        # A wall-like box 4.5 m ahead: its near face is an axis-aligned rectangle in the level front camera.
        (
            "front",
            (7.0, 0.5, 2.0, 2.0, 3.0),
            [(6.0, 1.5, 3.0), (6.0, -0.5, 3.0), (6.0, 1.5, 0.0), (6.0, -0.5, 0.0)],
        ),
        # A box on the left seen by the pitched left camera (a skewed quadrilateral).
        (
            "left",
            (0.5, 4.5, 2.0, 2.0, 1.8),
            [(-0.5, 3.5, 0.0), (1.5, 3.5, 0.0), (-0.5, 3.5, 1.8), (1.5, 3.5, 1.8)],
        ),
        # Behind the car, in the rear camera (yaw 180, pitch -30).
        (
            "rear",
            (-6.0, -0.5, 2.0, 2.0, 1.6),
            [(-5.0, 0.5, 0.0), (-5.0, -1.5, 0.0), (-5.0, 0.5, 1.6), (-5.0, -1.5, 1.6)],
        ),
    ],
)
def test_box_corners_project_where_drawn(cam_name, box, corners) -> None:
    x, y, length, width, height = box
    scene = make_test_scene([ego_box(EGO, x, y, 0.0, length, width, height)])
    img = SceneRenderer(scene).render_cameras(EGO, np.zeros((0, 2)))[0][cam_name]
    cam = RIG[cam_name]
    uv, z = project_ego_points(cam, np.array(corners), W, H)
    assert np.all(z > 0)
    centre = uv.mean(axis=0)
    for p in uv:
        step = (centre - p) / np.linalg.norm(centre - p)
        inside, outside = p + 2.0 * step, p - 2.0 * step
        assert is_green(pixel(img, inside)), (cam_name, p, pixel(img, inside))
        if 0 <= outside[0] < W and 0 <= outside[1] < H:
            assert not is_green(pixel(img, outside)), (cam_name, p, pixel(img, outside))
    # And nowhere far from the face's outline.
    green = np.array([[is_green(img[i, j]) for j in range(W)] for i in range(H)])
    ii, jj = np.nonzero(green)
    assert ii.size > 20
    assert jj.min() + 0.5 > uv[:, 0].min() - 1.5 and jj.max() + 0.5 < uv[:, 0].max() + 1.5
    assert ii.min() + 0.5 > uv[:, 1].min() - 1.5 and ii.max() + 0.5 < uv[:, 1].max() + 1.5


@pytest.mark.parametrize(
    ("cam_name", "line", "axis", "offset"),
    [
        ("front", ((5.0, -6.0), (5.0, 6.0)), 0, 5.0),  # across the road 5 m ahead: lifted x must be 5
        ("left", ((-6.0, 3.0), (6.0, 3.0)), 1, 3.0),  # along the car 3 m to the left: lifted y must be 3
        ("right", ((-6.0, -2.5), (6.0, -2.5)), 1, -2.5),
        ("rear", ((-5.0, -6.0), (-5.0, 6.0)), 0, -5.0),
    ],
)
def test_painted_line_lifts_to_its_ground_position(cam_name, line, axis, offset) -> None:
    a = to_world(EGO, *line[0])[:2]
    b = to_world(EGO, *line[1])[:2]
    lw = 0.15
    r = SceneRenderer(make_test_scene(lines=[(a, b)], line_width=lw))
    img = r.render_cameras(EGO, np.zeros((0, 2)))[0][cam_name].astype(float)
    cam = RIG[cam_name]
    bright = img.mean(axis=2)
    # White paint: bright and neutral (the sky is bright too, but blue).
    white = (bright > (88 + 235) / 2) & (np.abs(img[..., 2] - img[..., 0]) < 12)
    ii, jj = np.nonzero(white)
    assert ii.size > 50
    ground = lift_to_ground(cam, np.c_[jj + 0.5, ii + 0.5])
    dist = np.linalg.norm(ground - cam.position[:2], axis=1)
    # Every white pixel lifts onto the painted strip, give or take one pixel's ground footprint there.
    k = cam.intrinsics(W, H)
    footprint = dist**2 / (k[0, 0] * cam.position[2]) + 0.02
    assert np.all(np.abs(ground[:, axis] - offset) <= lw / 2 + footprint)
    # The brightness-weighted centre of the line is on the line (to a few centimetres).
    wts = bright[ii, jj] - 88
    assert abs(np.average(ground[:, axis], weights=wts) - offset) < 0.05
    # The projection of the line's centre (rig.project_ego_points) is white.
    mid = np.array([[*((np.array(line[0]) + np.array(line[1])) / 2), 0.0]])
    mid_uv, z = project_ego_points(cam, mid, W, H)
    if z[0] > 0 and 0 <= mid_uv[0, 0] < W and 0 <= mid_uv[0, 1] < H:
        assert pixel(bright, mid_uv[0]) > 150


def test_red_t_marks_the_target_slot() -> None:
    slot_x, slot_y = to_world(EGO, 6.0, 0.0)[:2]
    target = Slot(0, slot_x, slot_y, EGO[2], 5.5, 2.9)
    r = SceneRenderer(make_test_scene(target=target))
    img = r.render_cameras(EGO, np.zeros((0, 2)))[0]["front"].astype(int)
    red = (img[..., 0] > 150) & (img[..., 1] < 90) & (img[..., 2] < 90)
    assert red.sum() > 20
    ii, jj = np.nonzero(red)
    ground = lift_to_ground(RIG["front"], np.c_[jj + 0.5, ii + 0.5])
    assert np.all(np.abs(ground[:, 0] - 6.0) < 5.5 / 2 + 0.3) and np.all(np.abs(ground[:, 1]) < 2.9 / 2)


# ---------------------------------------------------------------------------------------------------- depth
def test_depth_of_ground_and_box_faces() -> None:
    scene = make_test_scene(
        [
            ego_box(EGO, 9.0, 0.0, 0.0, 2.0, 3.0, 3.0),
            ego_box(EGO, -7.0, 1.0, 0.4, 2.0, 2.0, 2.0, colour=(50, 50, 200)),
        ]
    )
    r = SceneRenderer(scene)
    _, depth = r.render_cameras(EGO, np.zeros((0, 2)), depth=True)
    # Ground: the analytic ray-ground z-depth of a pixel centre, from the rig alone.
    for name in CAMERA_NAMES:
        cam = RIG[name]
        k_inv = np.linalg.inv(cam.intrinsics(W, H))
        rot = cam.rotation_cam_to_ego()
        for row, col in ((H - 3, 5), (H - 10, W // 2), (H - 30, W - 8)):
            ray = rot @ k_inv @ np.array([col + 0.5, row + 0.5, 1.0])
            expected = -cam.position[2] / ray[2]
            if name == "front" and col == W // 2 and row < H - 20:
                continue  # behind the box
            assert depth[name][row, col] == pytest.approx(expected, rel=1e-4), (name, row, col)
    # The front face of the box ahead (the plane x = 8 in the ego frame) is 8 - 1.5 = 6.5 m deep in the level
    # front camera, everywhere on it.
    front = depth["front"]
    assert front[H // 2 - 10 : H // 2 + 10, W // 2 - 10 : W // 2 + 10] == pytest.approx(6.5, abs=1e-3)
    # A face seen by the pitched rear camera: depth = d / (n . ray) for the face plane n . p = d (camera frame).
    # Box 1 stands at ego (-7, 1) turned by 0.4 rad; its local +x face looks towards the ego.
    cam = RIG["rear"]
    rot_ce, pos_ce = cam.rotation_cam_to_ego(), np.array(cam.position)
    n_e = np.array([math.cos(0.4), math.sin(0.4), 0.0])
    p_e = np.array([-7.0, 1.0, 0.6]) + 1.0 * n_e  # centre of that face, 0.6 m up
    n_c, p_c = rot_ce.T @ n_e, rot_ce.T @ (p_e - pos_ce)
    uv, _ = project_ego_points(cam, p_e[None], W, H)
    col, row = int(uv[0, 0]), int(uv[0, 1])
    ray = np.linalg.inv(cam.intrinsics(W, H)) @ np.array([col + 0.5, row + 0.5, 1.0])
    assert depth["rear"][row, col] == pytest.approx((n_c @ p_c) / (n_c @ ray), rel=1e-4)
    assert depth["rear"][row, col] < 6.0


def test_painters_order_agrees_with_ray_casting() -> None:
    """Depth (the surface actually painted) against an exact ray caster, in dense realistic lots."""
    for scenario in ("perpendicular", "parallel"):
        rng = np.random.default_rng(5)
        scene = make_scene(LayoutOptions(scenario=scenario, occupancy=(0.9, 0.9)), rng)
        r = SceneRenderer(scene, max_range=1e4)  # the ray caster has no range limit either
        for _ in range(2):
            x, y, yaw = sample_start(scene, rng, VehicleParams(), distance_range=(0.0, 12.0))
            pose = (x, y, yaw + rng.uniform(-1.0, 1.0))
            _, depth = r.render_cameras(pose, np.zeros((0, 2)), depth=True)
            for cam in DEFAULT_RIG:
                ref = raycast_depth(scene, cam, pose, W, H)
                got = depth[cam.name]
                bad = np.abs(got - ref) / np.minimum(got, ref) > 0.02
                # Disagreements only on silhouettes (the filler paints up to half a pixel beyond an edge) ...
                assert bad.mean() < 0.03, (scenario, cam.name, bad.mean())
                # ... where the rendered depth is that of a neighbouring pixel's surface (or lies between them),
                # except for a few rim pixels of faces seen almost edge-on, whose plane is extrapolated there. A wrong
                # painter's order would fail this over whole regions.
                pad = np.pad(ref, 1, mode="edge")
                nbs = np.stack(
                    [pad[1 + a : 1 + a + H, 1 + b : 1 + b + W] for a in (-1, 0, 1) for b in (-1, 0, 1)]
                )
                near_nb = (np.abs(got - nbs) / np.minimum(got, nbs) <= 0.05).any(axis=0)
                between = (got >= 0.95 * nbs.min(axis=0)) & (got <= 1.05 * nbs.max(axis=0))
                assert (~(near_nb | between)).mean() < 0.005, (scenario, cam.name)


def test_range_culling() -> None:
    scene = make_test_scene([ego_box(EGO, 40.0, 0.0, 0.0, 2.0, 6.0, 4.0)])
    near_only = SceneRenderer(scene).render_cameras(EGO, np.zeros((0, 2)))[0]["front"]
    far_too = SceneRenderer(scene, max_range=100.0).render_cameras(EGO, np.zeros((0, 2)))[0]["front"]
    assert not any(is_green(p) for p in near_only.reshape(-1, 3))
    assert sum(is_green(p) for p in far_too.reshape(-1, 3)) > 10


def test_pedestrian_is_an_upright_prism() -> None:
    r = SceneRenderer(make_test_scene())
    ped = np.array([to_world(EGO, 5.0, 1.0)[:2]])
    pixels, depth = r.render_cameras(EGO, ped, depth=True)
    cam = RIG["front"]
    (body, head, beside), z = project_ego_points(
        cam, np.array([[5.0, 1.0, 0.8], [5.0, 1.0, 1.7], [5.0, 2.0, 0.8]]), W, H
    )
    img = pixels["front"]
    # Flat-shaded: the clothes' colour times a brightness factor.
    ratio = pixel(img, body).astype(float) / np.array(PED_CLOTHES)
    assert ratio.max() - ratio.min() < 0.1 and 0.3 < ratio.mean() <= 1.0
    skin = pixel(img, head).astype(float) / np.array(PED_SKIN)
    assert skin.max() - skin.min() < 0.1
    assert not np.array_equal(pixel(img, beside), pixel(img, body))
    # Depth on the body: the nearest point of the prism is a little nearer than its axis.
    d = pixel(depth["front"], body)
    assert z[0] - PEDESTRIAN_RADIUS - 0.05 < d < z[0]


# ---------------------------------------------------------------------------------------------------- helpers
def test_clip_polygon_near() -> None:
    square = np.array([[-1.0, -1.0, -1.0], [1.0, -1.0, -1.0], [1.0, 1.0, 3.0], [-1.0, 1.0, 3.0]])
    out = clip_polygon_near(square, 1.0)
    assert out.shape == (4, 3)
    assert np.all(out[:, 2] >= 1.0 - 1e-12)
    # The cut runs where z = 1: half way up the slope, at y = 0.
    assert np.allclose(np.sort(out[:, 1]), [0.0, 0.0, 1.0, 1.0])
    assert clip_polygon_near(square, 5.0).shape == (0, 3)
    np.testing.assert_array_equal(clip_polygon_near(square, -2.0), square)
    tri = np.array([[0.0, 0.0, 2.0], [1.0, 0.0, 0.0], [0.0, 1.0, 2.0]])
    assert clip_polygon_near(tri, 1.0).shape == (4, 3)  # a corner cut off a triangle leaves a quad


def test_split_box_pieces_cover_the_box() -> None:
    wall = Box(10.0, 5.0, 0.3, 23.0, 0.3, 2.0, (1, 2, 3), KIND_OBSTACLE)
    pieces = split_box(wall, 5.0)
    assert len(pieces) == 5
    assert sum(p.length * p.width for p, _ in pieces) == pytest.approx(23.0 * 0.3)
    assert np.mean([(p.x, p.y) for p, _ in pieces], axis=0) == pytest.approx((10.0, 5.0))
    # Inner ends are open (hidden), the two outer ends closed; the long sides are never open.
    opens = [o for _, o in pieces]
    assert opens[0] == (False, True, False, False) and opens[-1] == (False, False, False, True)
    car = Box(0.0, 0.0, 0.0, 4.8, 1.9, 1.5, (1, 2, 3), KIND_VEHICLE)
    assert split_box(car, 5.0) == [(car, (False, False, False, False))]


# ---------------------------------------------------------------------------------------------------- BEV
def _cells(spec: BevSpec) -> tuple[np.ndarray, np.ndarray]:
    xs, ys = spec.cell_centres()
    return np.meshgrid(xs, ys, indexing="ij")


def _in_rect(cx, cy, x, y, yaw, length, width, margin=0.0) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    lx = (cx - x) * c + (cy - y) * s
    ly = -(cx - x) * s + (cy - y) * c
    return (np.abs(lx) <= length / 2 + margin) & (np.abs(ly) <= width / 2 + margin)


def test_bev_raster_agrees_with_the_world() -> None:
    spec = BevSpec()
    car = (4.0, -3.0, 0.3, 4.5, 1.8)
    wall = (-6.03, 0.0, 0.0, 0.3, 30.0)  # off the cell boundaries (cells are 0.1 m)
    tgt = (-1.0, 6.0, math.pi / 2, 5.5, 2.9)
    target = Slot(0, *to_world(EGO, *tgt[:2], tgt[2]), tgt[3], tgt[4])
    far_car = ego_box(EGO, 30.0, 30.0, 0.0, 4.5, 1.8, 1.5)
    scene = make_test_scene(
        [
            ego_box(EGO, *car[:3], car[3], car[4], 1.5),
            ego_box(EGO, *wall[:3], wall[3], wall[4], 2.0, kind=KIND_OBSTACLE),
            far_car,
        ],
        target=target,
    )
    ped = (-2.0, -5.0)
    r = SceneRenderer(scene, bev=spec)
    bev = r.render_bev(EGO, np.array([to_world(EGO, *ped)[:2]]))
    assert bev.shape == (len(BEV_CLASSES), *spec.shape) and bev.dtype == np.uint8
    assert set(np.unique(bev)) <= {0, 1}
    cx, cy = _cells(spec)
    params = VehicleParams()
    expected = {
        "ego": (0.0, 0.0, 0.0, params.length, params.width),
        "vehicle": car,
        "obstacle": wall,
        "target": tgt,
    }
    for name, (x, y, yaw, length, width) in expected.items():
        got = bev[BEV_CLASSES.index(name)].astype(bool)
        inside = _in_rect(cx, cy, x, y, yaw, length, width)
        # A cell is set when the shape covers its centre, up to the rasteriser's rounding at the boundary.
        assert got.sum() == pytest.approx(inside.sum(), rel=0.04), name
        deep = _in_rect(cx, cy, x, y, yaw, length, width, margin=-spec.resolution)
        near = _in_rect(cx, cy, x, y, yaw, length, width, margin=spec.resolution)
        assert np.all(got[deep]), name
        assert not np.any(got & ~near), name
    disc = np.hypot(cx - ped[0], cy - ped[1])
    got = bev[BEV_CLASSES.index("pedestrian")].astype(bool)
    assert got.sum() == pytest.approx((disc <= PEDESTRIAN_RADIUS).sum(), rel=0.15)
    assert np.all(got[disc <= PEDESTRIAN_RADIUS - spec.resolution])
    assert not np.any(got[disc > PEDESTRIAN_RADIUS + spec.resolution])
    # Orientation: the car ahead (x > 0) and to the right (y < 0) lies at high rows and low columns.
    rows, cols = np.nonzero(bev[BEV_CLASSES.index("vehicle")])
    assert rows.min() > spec.shape[0] // 2 and cols.max() < spec.shape[1] // 2


def test_bev_of_a_generated_lot(lot) -> None:
    scene, r, pose, peds = lot
    bev = r.render_bev(pose, peds)
    assert bev[BEV_CLASSES.index("ego")].sum() == pytest.approx(4.7 * 1.85 / 0.01, rel=0.03)
    assert bev[BEV_CLASSES.index("target")].sum() > 0  # the start pose is within 10 m of the target
    assert bev[BEV_CLASSES.index("pedestrian")].sum() >= 2 * 20
    np.testing.assert_array_equal(bev, r.render_bev(pose, peds))


# ---------------------------------------------------------------------------------------------------- top view
def test_top_view(lot) -> None:
    scene, r, pose, peds = lot
    img = r.render_top_view(pose, 0.2, peds, size=256, extra_text=["step 3"])
    assert img.shape == (256, 256, 3) and img.dtype == np.uint8
    magenta = (img[..., 0] > 200) & (img[..., 1] < 80) & (img[..., 2] > 180)  # the ego
    assert magenta.sum() > 50
    whole = r.render_top_view(pose, 0.0, peds, size=256, window=None)
    assert whole.shape == (256, 256, 3)
    red = (whole[..., 0] > 180) & (whole[..., 1] < 80) & (whole[..., 2] < 80)
    assert red.sum() > 3  # the T of the target slot
    assert not np.array_equal(img, r.render_top_view(pose, 0.2, peds, size=256))  # the text is drawn
