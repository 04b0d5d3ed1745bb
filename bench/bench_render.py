"""Speed of the renderer: median milliseconds per call of render_cameras (4 cameras), render_bev and render_top_view.

Usage:
    .venv/bin/python bench/bench_render.py [--size 128] [--calls 400] [--cv-threads N] [--scenario perpendicular]

The scene is the perpendicular lot with about 40 parked cars (occupancy 0.68 of the 63 non-target slots), its four
walls and 4 pedestrians; the ego drives through start poses drawn by ``sample_start`` (turned a little, so that the
views vary). Runs in a few seconds; the timing loop is single-threaded Python (OpenCV's own threads as configured).
"""

from __future__ import annotations

import argparse
import statistics
import time

import cv2
import numpy as np

from gym_parking.layout import KIND_VEHICLE, LayoutOptions, make_scene, sample_start
from gym_parking.render import SceneRenderer
from gym_parking.vehicle import VehicleParams


def timings_ms(fn, args_list: list, calls: int) -> tuple[float, float, float]:
    """Median wall time, 10th percentile wall time and median thread CPU time of ``fn(*args)``, in ms, cycling
    through ``args_list`` after a short warm-up. On a shared machine the wall-time median includes waiting for a core;
    the CPU time does not."""
    for a in args_list[:5]:
        fn(*a)
    wall, cpu = [], []
    for i in range(calls):
        a = args_list[i % len(args_list)]
        t0, c0 = time.perf_counter(), time.thread_time()
        fn(*a)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
    wall.sort()
    return 1e3 * statistics.median(wall), 1e3 * wall[len(wall) // 10], 1e3 * statistics.median(cpu)


def report(label: str, t: tuple[float, float, float]) -> None:
    print(f"{label:<38} median {t[0]:7.3f} ms   p10 {t[1]:7.3f} ms   cpu median {t[2]:7.3f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="perpendicular", choices=["perpendicular", "parallel"])
    parser.add_argument("--size", type=int, default=128, help="camera image height and width, px")
    parser.add_argument("--calls", type=int, default=400)
    parser.add_argument(
        "--cv-threads", type=int, default=None, help="cv2.setNumThreads (default: leave as is)"
    )
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.cv_threads is not None:
        cv2.setNumThreads(args.cv_threads)
    rng = np.random.default_rng(args.seed)
    scene = make_scene(LayoutOptions(scenario=args.scenario, occupancy=(0.68, 0.68)), rng)
    params = VehicleParams()
    poses = []
    for _ in range(40):
        x, y, yaw = sample_start(scene, rng, params)
        poses.append((x, y, yaw + float(rng.uniform(-0.5, 0.5))))
    peds = [
        np.array([[x + 4.0, y + 1.0], [x - 3.0, y - 1.5], [x + 1.0, y + 3.0], [x + 8.0, y]])
        for x, y, _ in poses
    ]
    t0 = time.perf_counter()
    r = SceneRenderer(scene, image_size=(args.size, args.size))
    init_ms = 1e3 * (time.perf_counter() - t0)
    # A later episode of the same layout reuses the cached camera constants and painted lines (an env reset).
    again = make_scene(LayoutOptions(scenario=args.scenario, occupancy=(0.68, 0.68)), rng)
    t0 = time.perf_counter()
    SceneRenderer(again, image_size=(args.size, args.size))
    reinit_ms = 1e3 * (time.perf_counter() - t0)
    cars = sum(b.kind == KIND_VEHICLE for b in scene.boxes)
    print(
        f"scene={args.scenario} parked_cars={cars} boxes={len(scene.boxes)} pedestrians=4 "
        f"cameras={len(r.rig)}x{args.size}x{args.size} cv_threads={cv2.getNumThreads()}\n"
        f"SceneRenderer(): first {init_ms:.1f} ms, next scene of the same layout {reinit_ms:.1f} ms"
    )
    cases = list(zip(poses, peds, strict=True))
    report(
        "render_cameras (4 cams, no depth)",
        timings_ms(lambda p, q: r.render_cameras(p, q), cases, args.calls),
    )
    report(
        "render_cameras (4 cams, depth)",
        timings_ms(lambda p, q: r.render_cameras(p, q, depth=True), cases, args.calls),
    )
    report(
        f"render_bev ({r.bev_spec.shape[0]}x{r.bev_spec.shape[1]})",
        timings_ms(r.render_bev, cases, args.calls),
    )
    report(
        "render_top_view (512 px, 30 m window)",
        timings_ms(lambda p, q: r.render_top_view(p, 0.1, q), cases, max(50, args.calls // 8)),
    )


if __name__ == "__main__":
    main()
