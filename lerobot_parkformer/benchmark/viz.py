"""Pictures of the benchmark: evaluation video frames, per-slot success and training-curve plots (PNG, OpenCV only).

Evaluation frame (one per control step), left to right:
1. the top view (``env.render()``'s north-up view around the ego) with the path the controls lead to drawn on it:
   the expert's planned path (green) or, for a learned policy, the predicted control chunk rolled out through the
   car's kinematic model (magenta), and the controls written as text;
2. the four cameras tiled 2 x 2 (front, rear / left, right);
3. for a ParkFormer policy, the ego-centred ground-truth BEV (front up) with the goal cross-attention of the
   goal query over the BEV token grid as a heat map (the paper's Fig. 4d), and the pedestrians' predicted future
   positions (dots, yellow to red over the horizon) beside their true future positions (white crosses; the paper's
   Fig. 4h).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import cv2
import numpy as np

from gym_parking.render import GroundFrame
from gym_parking.rig import BEV_CLASSES, CAMERA_NAMES, BevSpec
from gym_parking.vehicle import FORWARD, REVERSE, VehicleState, step_vehicle

_SHIFT = 4
_ONE = 1 << _SHIFT
AA = cv2.LINE_AA


def top_view_frame(env) -> GroundFrame:
    """The ``GroundFrame`` that ``env.render()`` uses for its top view (same window rule as the renderer)."""
    u = env.unwrapped
    return u.renderer.top_view_frame((u.ego.x, u.ego.y), u.render_size)


def draw_world_path(img: np.ndarray, frame: GroundFrame, xy: np.ndarray, colour, thickness: int = 2) -> None:
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if len(xy) >= 2:
        cv2.polylines(img, [frame.to_fixed(xy)], False, colour, thickness, AA, _SHIFT)


def rollout_controls(env, actions: np.ndarray, substeps: int | None = None) -> np.ndarray:
    """Body-centre positions (N, 2) reached by applying ``actions`` (n, 3) from the env's current ego state."""
    u = env.unwrapped
    s = u.ego.copy() if isinstance(u.ego, VehicleState) else u.ego
    substeps = substeps or u.substeps
    pts = [(s.x, s.y)]
    for a in np.asarray(actions, dtype=np.float64).reshape(-1, 3):
        a = np.clip(a, u.action_space.low, u.action_space.high)
        gear = REVERSE if a[2] > 0.5 else FORWARD
        for _ in range(substeps):
            s = step_vehicle(s, float(a[0]), float(a[1]), gear, u.physics_dt, u.params)
        pts.append((s.x, s.y))
    return np.array(pts)


def expert_planned_path(expert) -> np.ndarray | None:
    """World (x, y) body-centre samples of the expert's current plan, if the expert exposes one."""
    for name in ("planned_path_xy", "path_xy"):
        fn = getattr(expert, name, None)
        if callable(fn):
            try:
                out = fn()
            except Exception:  # noqa: BLE001 - drawing only
                return None
            return None if out is None else np.asarray(out, dtype=np.float64).reshape(-1, 2)
    path = getattr(getattr(expert, "tracker", None), "path", None) or getattr(expert, "path", None)
    if path is not None and hasattr(path, "x") and hasattr(path, "yaw"):
        off = getattr(getattr(expert, "params", None), "rear_axle_offset", 1.45)
        x = np.asarray(path.x) + off * np.cos(path.yaw)
        y = np.asarray(path.y) + off * np.sin(path.yaw)
        return np.stack([x, y], axis=1)
    return None


def put_lines(img: np.ndarray, lines: list[str], org: tuple[int, int], scale: float = 0.45) -> None:
    for i, text in enumerate(lines):
        p = (org[0], org[1] + int(18 * i * scale / 0.45))
        cv2.putText(img, text, p, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 3, AA)
        cv2.putText(img, text, p, cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1, AA)


def env_frame(
    env,
    path_xy: np.ndarray | None = None,
    path_colour=(60, 220, 60),
    controls: np.ndarray | None = None,
    label: str | None = None,
) -> np.ndarray:
    """Top view with an optional path and control list, plus the four cameras tiled (as ``env.render()``)."""
    u = env.unwrapped
    img = np.ascontiguousarray(u.render())
    size = u.render_size
    top = img[:, :size]
    if path_xy is not None:
        draw_world_path(top, top_view_frame(env), path_xy, path_colour)
    text = []
    if label:
        text.append(label)
    if controls is not None:
        for i, a in enumerate(np.asarray(controls).reshape(-1, 3)[:4]):
            text.append(f"u[{i}] tb={a[0]:+.2f} st={a[1]:+.2f} R={int(a[2] > 0.5)}")
    if text:
        put_lines(top, text, (6, size - 12 - 18 * (len(text) - 1)))
    if img.shape[1] == size:  # cameras not tiled by the env: tile them here
        pixels, _ = u.renderer.render_cameras((u.ego.x, u.ego.y, u.ego.yaw), _peds_xy(u), depth=False)
        tile = size // 2
        cams = [cv2.resize(pixels[n], (tile, tile), interpolation=cv2.INTER_NEAREST) for n in CAMERA_NAMES]
        grid = np.concatenate([np.concatenate(cams[:2], axis=1), np.concatenate(cams[2:], axis=1)], axis=0)
        img = np.concatenate([img, grid], axis=1)
    return img


def _peds_xy(u) -> np.ndarray:
    return np.array([p.position for p in u.pedestrians if p.active], dtype=np.float64).reshape(-1, 2)


# ---------------------------------------------------------------------------------------------- BEV panel
_BEV_COLOURS = {
    "vehicle": (90, 120, 200),
    "obstacle": (140, 130, 120),
    "target": (220, 60, 60),
    "pedestrian": (250, 200, 40),
    "ego": (60, 200, 240),
}


def bev_rgb(bev: np.ndarray) -> np.ndarray:
    """(C, rows, cols) GT BEV masks -> RGB image in the BEV convention (row = ego x, col = ego y)."""
    img = np.full((*bev.shape[1:], 3), 35, dtype=np.uint8)
    for name in ("obstacle", "vehicle", "target", "pedestrian", "ego"):
        img[bev[BEV_CLASSES.index(name)] > 0] = _BEV_COLOURS[name]
    return img


def ego_to_bev_pixel(xy: np.ndarray, spec: BevSpec, scale: float) -> np.ndarray:
    """Ego-frame points (..., 2) to DISPLAY pixel (col, row) of a front-up, left-left BEV picture."""
    xy = np.asarray(xy, dtype=np.float64)
    rows, cols = spec.shape
    r = (xy[..., 0] - spec.x_min) / spec.resolution
    c = (xy[..., 1] - spec.y_min) / spec.resolution
    # display: flip both axes (front up, ego left on the image's left)
    return np.stack([(cols - c) * scale, (rows - r) * scale], axis=-1)


def bev_panel(
    env,
    size: int,
    extent: tuple[float, float, float, float],
    attention: np.ndarray | None = None,
    ped_pred: np.ndarray | None = None,
    ped_present: np.ndarray | None = None,
    ped_true_future: np.ndarray | None = None,
) -> np.ndarray:
    """The BEV with the goal cross-attention heat map and predicted vs true pedestrian futures.

    Args:
        env: the env (its renderer draws the GT BEV around the current ego pose).
        size: output side, pixels.
        extent: (x_min, x_max, y_min, y_max) metres of the policy's BEV grid.
        attention: (G, G) attention weights in the BEV convention (row = ego x, col = ego y), or None.
        ped_pred: (K, F, 2) predicted pedestrian positions, ego frame, metres.
        ped_present: (K,) which pedestrians are present now.
        ped_true_future: (K, F, 2) true future positions (ego frame at this step), NaN where unknown.
    """
    u = env.unwrapped
    x0, x1, y0, y1 = (float(v) for v in extent)
    res = (x1 - x0) / 200.0
    spec = BevSpec(x0, x1, y0, y1, res)
    from gym_parking.render import SceneRenderer

    key = (spec, id(u.scene))
    cache = getattr(u, "_benchmark_bev_renderer", None)
    if cache is None or cache[0] != key:
        rend = SceneRenderer(u.scene, image_size=(16, 16), bev=spec, ego_params=u.params)
        u._benchmark_bev_renderer = (key, rend)
    rend = u._benchmark_bev_renderer[1]
    bev = rend.render_bev((u.ego.x, u.ego.y, u.ego.yaw), _peds_xy(u))
    img = bev_rgb(bev)[::-1, ::-1]
    img = cv2.resize(np.ascontiguousarray(img), (size, size), interpolation=cv2.INTER_NEAREST)
    if attention is not None:
        att = np.asarray(attention, dtype=np.float64)[::-1, ::-1]
        att = (att - att.min()) / max(att.max() - att.min(), 1e-12)
        att_px = cv2.resize(att.astype(np.float32), (size, size), interpolation=cv2.INTER_NEAREST)
        heat = cv2.applyColorMap((att_px * 255).astype(np.uint8), cv2.COLORMAP_JET)[..., ::-1]
        # Opacity follows the weight: low attention leaves the BEV visible, the peak is 75 % heat.
        alpha = (0.15 + 0.6 * att_px)[..., None]
        img = (img * (1.0 - alpha) + heat * alpha).astype(np.uint8)
    scale = size / spec.shape[0]
    if ped_true_future is not None:
        for k in range(ped_true_future.shape[0]):
            for p in ego_to_bev_pixel(ped_true_future[k], spec, scale):
                if np.all(np.isfinite(p)):
                    c = (int(p[0]), int(p[1]))
                    cv2.drawMarker(img, c, (255, 255, 255), cv2.MARKER_CROSS, 6, 1, AA)
    if ped_pred is not None:
        present = np.ones(ped_pred.shape[0], bool) if ped_present is None else np.asarray(ped_present, bool)
        n_f = ped_pred.shape[1]
        for k in np.flatnonzero(present):
            pts = ego_to_bev_pixel(ped_pred[k], spec, scale)
            for f, p in enumerate(pts):
                t = f / max(n_f - 1, 1)
                colour = (255, int(230 * (1 - t)), 0)
                cv2.circle(img, (int(p[0]), int(p[1])), 3, colour, -1, AA)
    put_lines(img, ["BEV + goal attention" if attention is not None else "BEV (no goal attention)"], (6, 16))
    put_lines(img, ["pred ped: dots, true: +"], (6, size - 8))
    return img


def true_pedestrian_future(ped_world: list[np.ndarray], t: int, horizon: int, ego_pose) -> np.ndarray:
    """(K, F, 2) true future positions at steps t+1..t+F in the ego frame of step t (NaN where absent/unknown).

    ``ped_world[s]`` is the (K, 2) world positions at step s with NaN for absent pedestrians (tracker order).
    """
    k = ped_world[t].shape[0]
    out = np.full((k, horizon, 2), np.nan)
    x, y, yaw = ego_pose
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, s], [-s, c]])
    for f in range(horizon):
        if t + 1 + f < len(ped_world):
            out[:, f] = (ped_world[t + 1 + f] - np.array([x, y])) @ rot.T
    return out


def tracker_world_positions(env) -> np.ndarray:
    """(K, 2) world positions of the pedestrians in the observation's order (NaN where absent)."""
    u = env.unwrapped
    out = np.full((u.max_pedestrians, 2), np.nan)
    for k, p in enumerate(u.pedestrians[: u.max_pedestrians]):
        if p.active:
            out[k] = p.position
    return out


def hstack_frames(frames: list[np.ndarray]) -> np.ndarray:
    h = max(f.shape[0] for f in frames)
    padded = [np.pad(f, ((0, h - f.shape[0]), (0, 0), (0, 0))) if f.shape[0] < h else f for f in frames]
    return np.concatenate(padded, axis=1)


def write_mp4(path: str | Path, frames: list[np.ndarray], fps: int) -> str:
    from lerobot.utils.io_utils import write_video

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    write_video(str(path), frames, fps)
    return str(path)


# ---------------------------------------------------------------------------------------------- plots
_PALETTE = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75)]


def _canvas(w: int, h: int) -> np.ndarray:
    return np.full((h, w, 3), 255, dtype=np.uint8)


def _text(img, s, org, scale=0.45, colour=(0, 0, 0), thick=1):
    cv2.putText(img, s, org, cv2.FONT_HERSHEY_SIMPLEX, scale, colour, thick, AA)


def bar_plot(
    groups: list[str],
    series: dict[str, list[float]],
    title: str,
    path: str | Path,
    ylabel: str = "success (%)",
) -> str:
    """Grouped bar chart (values 0..100) as a PNG, drawn with OpenCV."""
    n_g, n_s = len(groups), max(1, len(series))
    w, h = max(480, 70 + n_g * (16 * n_s + 14)), 370
    left, right, top, bottom = 55, 15, 50, 70
    img = _canvas(w, h)
    _text(img, title, (left, 20), 0.55, thick=1)
    ph = h - top - bottom
    for v in range(0, 101, 20):
        y = top + ph - int(ph * v / 100)
        cv2.line(img, (left, y), (w - right, y), (225, 225, 225), 1)
        _text(img, f"{v}", (left - 32, y + 4), 0.4)
    _text(img, ylabel, (4, top - 12), 0.4)
    gw = (w - left - right) / max(n_g, 1)
    bw = max(3, int((gw - 10) / n_s))
    for gi, g in enumerate(groups):
        x0 = left + int(gi * gw) + 5
        for si, (_, vals) in enumerate(series.items()):
            v = vals[gi]
            if v is None or not math.isfinite(v):
                continue
            x = x0 + si * bw
            y = top + ph - int(ph * max(0.0, min(100.0, v)) / 100)
            cv2.rectangle(img, (x, y), (x + bw - 1, top + ph), _PALETTE[si % len(_PALETTE)], -1)
        _text(img, g, (x0, top + ph + 16), 0.38)
    for si, name in enumerate(series):
        x = left + 150 * si
        cv2.rectangle(img, (x, h - 28), (x + 12, h - 16), _PALETTE[si % len(_PALETTE)], -1)
        _text(img, name, (x + 16, h - 17), 0.42)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), img[..., ::-1])
    return str(path)


def line_plot(
    curves: dict[str, tuple[list[float], list[float]]], title: str, path: str | Path, xlabel: str, ylabel: str
) -> str:
    """Line plot of one or more (x, y) curves as a PNG (OpenCV)."""
    w, h = 640, 380
    left, right, top, bottom = 70, 20, 40, 60
    img = _canvas(w, h)
    _text(img, title, (left, 24), 0.55)
    xs = [x for xx, _ in curves.values() for x in xx]
    ys = [y for _, yy in curves.values() for y in yy if math.isfinite(y)]
    if not xs or not ys:
        _text(img, "no data", (w // 2 - 30, h // 2))
    else:
        x_lo, x_hi = min(xs), max(xs) if max(xs) > min(xs) else min(xs) + 1
        y_lo, y_hi = min(ys), max(ys) if max(ys) > min(ys) else min(ys) + 1
        pw, ph = w - left - right, h - top - bottom

        def px(x, y):
            return (
                left + int(pw * (x - x_lo) / (x_hi - x_lo)),
                top + ph - int(ph * (y - y_lo) / (y_hi - y_lo)),
            )

        for i in range(5):
            yv = y_lo + (y_hi - y_lo) * i / 4
            p = px(x_lo, yv)
            cv2.line(img, (left, p[1]), (w - right, p[1]), (225, 225, 225), 1)
            _text(img, f"{yv:.3g}", (4, p[1] + 4), 0.38)
            xv = x_lo + (x_hi - x_lo) * i / 4
            q = px(xv, y_lo)
            _text(img, f"{xv:.4g}", (q[0] - 10, top + ph + 16), 0.38)
        for ci, (name, (xx, yy)) in enumerate(curves.items()):
            pts = np.array([px(x, y) for x, y in zip(xx, yy, strict=True) if math.isfinite(y)], np.int32)
            if len(pts) >= 2:
                cv2.polylines(img, [pts], False, _PALETTE[ci % len(_PALETTE)], 2, AA)
            elif len(pts) == 1:
                cv2.circle(img, tuple(int(v) for v in pts[0]), 3, _PALETTE[ci % len(_PALETTE)], -1)
            cv2.rectangle(
                img,
                (left + 160 * ci, h - 22),
                (left + 160 * ci + 12, h - 10),
                _PALETTE[ci % len(_PALETTE)],
                -1,
            )
            _text(img, name, (left + 160 * ci + 16, h - 11), 0.42)
        _text(img, xlabel, (w // 2 - 20, h - 30), 0.42)
        _text(img, ylabel, (4, top - 8), 0.42)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), img[..., ::-1])
    return str(path)


_LOG_RE = re.compile(r"step:(?P<step>[0-9.]+[KMB]?)\s.*?loss:(?P<loss>[-0-9.e+]+)")


def _parse_count(s: str) -> float:
    mult = {"K": 1e3, "M": 1e6, "B": 1e9}
    return float(s[:-1]) * mult[s[-1]] if s and s[-1] in mult else float(s)


def training_curve(train_dir: str | Path) -> tuple[list[float], list[float]]:
    """(steps, losses) of a lerobot-train run.

    lerobot-train (0.6.1) logs ``step:<n> smpl:... ep:... epch:... loss:<x> grdn:... lr:...`` lines every
    ``--log_freq`` steps (to stdout; keep it with ``| tee <output_dir>/train.log``). This reads, in order: a JSON lines
    file ``<train_dir>/metrics.jsonl`` (``{"step":..,"loss":..}`` per line, if a trainer wrote one), else any
    ``*.log`` / ``*.txt`` file under ``train_dir`` with such lines.
    """
    d = Path(train_dir)
    jl = d / "metrics.jsonl"
    steps, losses = [], []
    if jl.exists():
        for line in jl.read_text().splitlines():
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            if "step" in rec and "loss" in rec:
                steps.append(float(rec["step"]))
                losses.append(float(rec["loss"]))
        if steps:
            return steps, losses
    for f in sorted(list(d.glob("*.log")) + list(d.glob("*.txt"))):
        for line in f.read_text(errors="replace").splitlines():
            m = _LOG_RE.search(line)
            if m:
                steps.append(_parse_count(m.group("step")))
                losses.append(float(m.group("loss")))
    # lerobot-train prints the step rounded ("2K"); with its log_freq known, line i is step log_freq * (i + 1).
    log_freq = _train_log_freq(d)
    if steps and log_freq:
        steps = [float(log_freq * (i + 1)) for i in range(len(steps))]
    return steps, losses


def _train_log_freq(d: Path) -> int | None:
    for cfg in sorted(d.glob("checkpoints/*/pretrained_model/train_config.json")) + [d / "train_config.json"]:
        if cfg.exists():
            try:
                return int(json.loads(cfg.read_text()).get("log_freq") or 0) or None
            except (ValueError, json.JSONDecodeError):
                return None
    return None


def scatter_plot(
    points: list[tuple[float, float, str]],
    title: str,
    path: str | Path,
    xlabel: str,
    ylabel: str,
    diagonal: float | None = None,
) -> str:
    """Scatter of (x, y, label) points as a PNG (OpenCV); both axes start at 0. Points with a non-empty label are
    drawn larger and named. ``diagonal``: draw the line x + y = diagonal (points on it have the same sum)."""
    w, h = 640, 480
    left, right, top, bottom = 60, 20, 40, 50
    img = _canvas(w, h)
    _text(img, title, (left, 24), 0.5)
    finite = [(x, y, s) for x, y, s in points if math.isfinite(x) and math.isfinite(y)]
    x_hi = max([x for x, _, _ in finite] + [diagonal or 0.0, 1.0]) * 1.1
    y_hi = max([y for _, y, _ in finite] + [diagonal or 0.0, 1.0]) * 1.1
    pw, ph = w - left - right, h - top - bottom

    def px(x: float, y: float) -> tuple[int, int]:
        return left + int(pw * x / x_hi), top + ph - int(ph * y / y_hi)

    for i in range(6):
        xv, yv = x_hi * i / 5, y_hi * i / 5
        cv2.line(img, (left, px(0, yv)[1]), (w - right, px(0, yv)[1]), (225, 225, 225), 1)
        cv2.line(img, (px(xv, 0)[0], top), (px(xv, 0)[0], top + ph), (235, 235, 235), 1)
        _text(img, f"{yv:.3g}", (8, px(0, yv)[1] + 4), 0.38)
        _text(img, f"{xv:.3g}", (px(xv, 0)[0] - 10, top + ph + 16), 0.38)
    if diagonal is not None and diagonal > 0:
        cv2.line(img, px(0, diagonal), px(diagonal, 0), (150, 150, 150), 1, AA)
    for x, y, s in finite:
        if s:
            cv2.circle(img, px(x, y), 5, _PALETTE[3], -1, AA)
            _text(img, s, (px(x, y)[0] + 7, px(x, y)[1] - 5), 0.4, _PALETTE[3])
        else:
            cv2.circle(img, px(x, y), 3, _PALETTE[0], -1, AA)
    _text(img, xlabel, (w // 2 - 60, h - 12), 0.42)
    _text(img, ylabel, (left + 6, top + 14), 0.42)  # inside the frame: the title holds the top margin
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), img[..., ::-1])
    return str(path)
