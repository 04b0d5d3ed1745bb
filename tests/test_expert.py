"""The scripted expert: Reeds-Shepp conversion, planner geometry, pedestrian yielding and closed-loop success."""

from __future__ import annotations

import math
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
import rsplan

import gym_parking  # noqa: F401  (registers the env ids)
from gym_parking.action_bins import DEFAULT_ACTION_BINS
from gym_parking.expert import (
    ExpertConfig,
    ParkingExpert,
    run_expert_episodes,
    summarize,
    with_opening_margin,
)
from gym_parking.expert.cli import main as cli_main
from gym_parking.expert.controller import (
    PedestrianGuard,
    YieldConfig,
    arc_poses,
    creep_times,
    gear_segments,
    speed_limit_pedal,
    speed_profile,
)
from gym_parking.expert.expert import (
    OPENING_LENGTH,
    ego_pose_from_obs,
    expert_config_from_dict,
    wrong_gear_to_brake,
)
from gym_parking.expert.geometry import (
    ClearanceMap,
    Primitive,
    box_corners,
    box_sdf,
    centre_to_rear,
    footprint_template,
    primitives_end,
    rear_to_centre,
    sample_primitives,
)
from gym_parking.expert.planner import Planner, reeds_shepp_words, reverse_primitives
from gym_parking.pedestrians import PEDESTRIAN_RADIUS, Pedestrian
from gym_parking.vehicle import VehicleParams, footprint, wrap_angle

GYM_IDS = {"perpendicular": "gym_parking/Perpendicular-v0", "parallel": "gym_parking/Parallel-v0"}
PARAMS = VehicleParams()


def _env(scenario: str, **kwargs):
    return gym.make(GYM_IDS[scenario], use_cameras=False, render_mode=None, **kwargs)


# ---------------------------------------------------------------------------------------------- geometry
def test_centre_rear_roundtrip() -> None:
    rear = centre_to_rear(3.0, -2.0, 0.7, PARAMS.rear_axle_offset)
    assert math.hypot(rear[0] - 3.0, rear[1] + 2.0) == pytest.approx(PARAMS.rear_axle_offset)
    assert rear_to_centre(*rear, PARAMS.rear_axle_offset) == pytest.approx((3.0, -2.0, 0.7))


def test_primitives_sample_to_their_end() -> None:
    prims = [Primitive(0.2, 1, 2.0), Primitive(0.0, -1, 1.5), Primitive(-0.2, -1, 3.0)]
    sp = sample_primitives((1.0, 2.0, 0.3), prims, step=0.05)
    assert sp.end_pose == pytest.approx(primitives_end((1.0, 2.0, 0.3), prims))
    assert sp.length == pytest.approx(6.5)
    # Consecutive samples are at most a step apart and the driven distance matches the arc length.
    d = np.hypot(np.diff(sp.x), np.diff(sp.y))
    assert d.max() <= 0.05 + 1e-9
    assert d.sum() == pytest.approx(6.5, rel=1e-3)
    # Driving a path backwards returns to its start.
    back = primitives_end(sp.end_pose, reverse_primitives(prims))
    assert back == pytest.approx((1.0, 2.0, 0.3), abs=1e-9)


def test_reeds_shepp_words_reach_goal_and_match_rsplan_shortest() -> None:
    rng = np.random.default_rng(0)
    radius = 4.7
    for _ in range(40):
        start = (float(rng.uniform(-5, 5)), float(rng.uniform(-5, 5)), float(rng.uniform(-3, 3)))
        goal = (float(rng.uniform(-10, 10)), float(rng.uniform(-10, 10)), float(rng.uniform(-3, 3)))
        words = reeds_shepp_words(start, goal, radius)
        assert words, "Reeds-Shepp always has a solution"
        for w in words:
            end = primitives_end(start, w)
            assert math.hypot(end[0] - goal[0], end[1] - goal[1]) < 1e-3
            assert abs(wrap_angle(end[2] - goal[2])) < 1e-3
            assert all(abs(p.curvature) <= 1 / radius + 1e-12 and p.direction in (1, -1) for p in w)
        shortest = min(sum(p.length for p in w) for w in words)
        ref = rsplan.path(start, goal, radius, 0.0, 0.1, length_tolerance=0.0)
        assert shortest == pytest.approx(ref.total_length, abs=1e-6)


def _point_box_distance(pts: np.ndarray, box) -> np.ndarray:
    """Exact distance from points (M, 2) to a scene box (0 inside)."""
    dx, dy = pts[:, 0] - box.x, pts[:, 1] - box.y
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    qx = np.abs(c * dx + s * dy) - box.length / 2
    qy = np.abs(-s * dx + c * dy) - box.width / 2
    return np.hypot(np.maximum(qx, 0), np.maximum(qy, 0))


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points p (M, 2) to the segment a-b."""
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)


def _convex_distance(pa: np.ndarray, pb: np.ndarray) -> float:
    """Exact distance between two convex polygons (corners in order), 0 if they overlap."""
    for poly, other in ((pa, pb), (pb, pa)):  # separating axis test on both polygons' edge normals
        for i in range(len(poly)):
            e = poly[(i + 1) % len(poly)] - poly[i]
            n = np.array([-e[1], e[0]])
            if (poly @ n).max() < (other @ n).min() or (other @ n).max() < (poly @ n).min():
                break
        else:
            continue
        break
    else:
        return 0.0
    d = np.inf
    for poly, other in ((pa, pb), (pb, pa)):
        for i in range(len(other)):
            d = min(d, float(_segment_distance(poly, other[i], other[(i + 1) % len(other)]).min()))
    return d


def test_clearance_map_never_overstates() -> None:
    env = _env("perpendicular")
    env.reset(seed=3)
    scene = env.unwrapped.scene
    cmap = ClearanceMap(scene)
    rng = np.random.default_rng(1)
    x0, y0, x1, y1 = scene.bounds
    pts = np.stack([rng.uniform(x0 + 0.5, x1 - 0.5, 2000), rng.uniform(y0 + 0.5, y1 - 0.5, 2000)], axis=1)
    true = np.min([_point_box_distance(pts, b) for b in scene.boxes], axis=0)
    true = np.minimum.reduce([true, pts[:, 0] - x0, x1 - pts[:, 0], pts[:, 1] - y0, y1 - pts[:, 1]])
    est = cmap.clearance(pts)
    assert np.all(est <= true + 1e-6)
    assert np.all(est >= true - 0.1)  # and it is not uselessly pessimistic


def test_footprint_template_covers_outline() -> None:
    tpl = footprint_template(PARAMS, spacing=0.2)
    rear = -(PARAMS.length / 2 - PARAMS.rear_axle_offset)
    assert tpl[:, 0].min() == pytest.approx(rear)
    assert tpl[:, 0].max() == pytest.approx(rear + PARAMS.length)
    assert np.abs(tpl[:, 1]).max() == pytest.approx(PARAMS.width / 2)


# ---------------------------------------------------------------------------------------------- planner
@pytest.mark.parametrize("scenario,seeds", [("perpendicular", (0, 7, 34)), ("parallel", (0, 23, 55))])
def test_planned_path_is_feasible(scenario: str, seeds: tuple[int, ...]) -> None:
    """The plan ends at the goal, respects the turning radius and keeps its margin from every box
    (checked with exact rectangle distances, independently of the planner's grid and checker)."""
    env = _env(scenario, max_pedestrians=0)
    for seed in seeds:
        env.reset(seed=seed)
        u = env.unwrapped
        expert = ParkingExpert()
        expert.reset(env)
        plan = expert.last_plan
        assert plan is not None and plan.path is not None, f"{scenario} seed {seed}: no plan"
        path = plan.path
        # Starts at the car, ends at the slot centre with the goal heading.
        start = centre_to_rear(u.ego.x, u.ego.y, u.ego.yaw, PARAMS.rear_axle_offset)
        assert (path.x[0], path.y[0]) == pytest.approx(start[:2], abs=1e-9)
        cx, cy, cyaw = rear_to_centre(*path.end_pose, PARAMS.rear_axle_offset)
        t = u.scene.target
        assert math.hypot(cx - t.x, cy - t.y) < 1e-3
        assert abs(wrap_angle(cyaw - t.yaw)) < 1e-3
        # Turning radius: never tighter than the planning radius, which is wider than the car's.
        radius = expert.planner_configs[0].turn_radius
        assert radius > PARAMS.min_turning_radius
        assert np.abs(path.curvature).max() <= 1.0 / radius + 1e-9
        # Reverse-in for perpendicular slots: the last gear segment is driven backwards into the slot.
        if scenario == "perpendicular":
            a, b = gear_segments(path)[-1]
            assert path.direction[a] == -1
        # Collision-free with margin, exact geometry.
        margin = min(pc.margin for pc in expert.planner_configs) - 0.01
        boxes = [
            (box_corners(b), np.array([b.x, b.y]), math.hypot(b.length, b.width) / 2) for b in u.scene.boxes
        ]
        x0, y0, x1, y1 = u.scene.bounds
        for k in range(0, len(path.x), 2):
            c = rear_to_centre(path.x[k], path.y[k], path.yaw[k], PARAMS.rear_axle_offset)
            car = footprint(*c, PARAMS.length, PARAMS.width)
            for corners, centre, reach in boxes:
                if np.linalg.norm(centre - np.array(c[:2])) > reach + 3.0 + margin:
                    continue  # too far to matter
                gap = _convex_distance(car, corners)
                assert gap > margin, f"{scenario} seed {seed}: sample {k} is {gap:.3f} m from a box"
            assert (
                x0 < car[:, 0].min()
                and car[:, 0].max() < x1
                and y0 < car[:, 1].min()
                and car[:, 1].max() < y1
            )


def _opening_gap(u, path, length: float) -> float:
    """Smallest exact distance (m) of the car outline to any box over a path's first ``length`` m."""
    boxes = [box_corners(b) for b in u.scene.boxes]
    gaps = []
    for k in np.flatnonzero(path.s <= length)[::2]:
        car = footprint(
            *rear_to_centre(path.x[k], path.y[k], path.yaw[k], PARAMS.rear_axle_offset),
            PARAMS.length,
            PARAMS.width,
        )
        gaps.append(min(_convex_distance(car, corners) for corners in boxes))
    return min(gaps)


def test_opening_margin_widens_a_tight_street_opening_and_still_parks() -> None:
    """From the protocol's street start slot 1 / pose 1 the expert's opening passes about 0.2 m from a parked car;
    with ``with_opening_margin(0.5)`` the path's first 4 m keep 0.5 m (exact geometry) and it still parks."""
    from lerobot_parkformer.benchmark.protocol import make_runs

    run = next(
        r for r in make_runs("parallel") if (r.target_slot, r.start_pose_index, r.repetition) == (1, 1, 0)
    )
    gaps, parked = {}, {}
    for name, config in (("plain", ExpertConfig()), ("wide", with_opening_margin(ExpertConfig(), 0.5))):
        env = _env("parallel")
        obs, _ = env.reset(seed=run.seed, options=run.reset_options())
        expert = ParkingExpert(config, snap=True)
        expert.reset(env)
        gaps[name] = _opening_gap(env.unwrapped, expert.last_plan.path, OPENING_LENGTH)
        info, done = {}, False
        while not done:
            obs, _, terminated, truncated, info = env.step(expert.act(obs))
            done = terminated or truncated
        parked[name] = info.get("termination")
        env.close()
    assert gaps["plain"] < 0.35, gaps
    assert gaps["wide"] > 0.49, gaps
    assert parked == {"plain": "success", "wide": "success"}


def test_opening_margin_binds_only_where_the_start_keeps_it() -> None:
    """A start closer to an obstacle than the opening margin plans exactly as without it (else it could never
    leave), and a margin not above the planner's own is refused."""
    env = _env("parallel", max_pedestrians=0)
    env.reset(seed=0)
    expert = ParkingExpert()
    expert.reset(env)
    u = env.unwrapped
    start = centre_to_rear(u.ego.x, u.ego.y, u.ego.yaw, PARAMS.rear_axle_offset)
    base = expert.planner_configs[0]
    start_gap = float(
        expert.cmap.pose_clearance(np.array([start]), footprint_template(PARAMS, spacing=0.1))[0]
    )
    held = replace(base, opening_margin=start_gap + 0.3)
    plain = Planner(expert.cmap, PARAMS, base).plan(start, expert.goal)
    same = Planner(expert.cmap, PARAMS, held).plan(start, expert.goal)
    assert plain.path is not None and same.primitives == plain.primitives
    with pytest.raises(ValueError, match="opening_margin"):
        Planner(expert.cmap, PARAMS, replace(base, opening_margin=base.margin))
    with pytest.raises(ValueError, match="opening margin"):
        with_opening_margin(ExpertConfig(), 0.1)


# ---------------------------------------------------------------------------------------------- tracker
def test_speed_profile_stops_at_the_end_and_slows_at_curvature_jumps() -> None:
    from gym_parking.expert.controller import TrackerConfig

    cfg = TrackerConfig()
    prims = [Primitive(0.0, -1, 4.0), Primitive(0.21, -1, 4.0), Primitive(-0.21, -1, 4.0)]
    sp = sample_primitives((0.0, 0.0, 0.0), prims)
    v = speed_profile(sp.s, sp.curvature, cfg.speed_reverse, PARAMS, cfg)
    assert v[-1] == 0.0 and v.max() <= cfg.speed_reverse
    jump = int(np.searchsorted(sp.s, 8.0))  # the full-lock reversal
    swing = 2 * math.atan(PARAMS.wheelbase * 0.21) / PARAMS.max_steer_rate  # seconds the wheel needs
    cap = max(cfg.creep_speed, cfg.transition_distance / swing)
    assert v[jump] <= cap + 1e-9 < v[int(np.searchsorted(sp.s, 2.0))]
    # The profile never asks for more braking than its deceleration (until the creep floor).
    ds = np.diff(sp.s)
    assert np.all(np.diff(v**2) >= -2 * cfg.decel * ds - 1e-6)


def test_ego_pose_from_observation_is_exact() -> None:
    env = _env("parallel", max_pedestrians=0)
    obs, _ = env.reset(seed=5)
    for _ in range(15):
        obs, *_ = env.step(np.array([0.5, 0.3, 0.0], dtype=np.float32))
    u = env.unwrapped
    t = u.scene.target
    x, y, yaw = ego_pose_from_obs(obs, t.x, t.y, t.yaw)
    assert (x, y) == pytest.approx((u.ego.x, u.ego.y), abs=1e-4)
    assert abs(wrap_angle(yaw - u.ego.yaw)) < 1e-5


# ---------------------------------------------------------------------------------------------- yielding
def _obs_peds(rows: list[tuple[np.ndarray, np.ndarray] | None], history: int = 10) -> np.ndarray:
    """Ego-frame pedestrian observation (ego at the origin, heading +x): (position, velocity) per pedestrian,
    a constant-velocity history behind it."""
    out = np.zeros((len(rows), history, 7), dtype=np.float32)
    for k, row in enumerate(rows):
        if row is None:
            continue
        pos, vel = row
        for h in range(history):
            out[k, h, 0:2] = pos - vel * 0.1 * (history - 1 - h)
            out[k, h, 2:4] = vel
            out[k, h, 6] = 1.0
    return out


def test_guard_predicts_conflicts_in_space_and_time() -> None:
    guard = PedestrianGuard(PARAMS)
    # The car (rear axle at the origin, heading +x) drives 6 m straight ahead at 1.5 m/s.
    xs = np.arange(0.0, 6.01, 0.25)
    swept = np.stack([xs, np.zeros_like(xs), np.zeros_like(xs)], axis=1)
    times = xs / 1.5
    ego = (PARAMS.rear_axle_offset, 0.0, 0.0)  # body centre of that rear-axle pose
    front = 3.8  # rear axle to front bumper

    def hazard(*rows):
        return guard.hazard(_obs_peds(list(rows)), ego, swept, times)

    assert not hazard(None)
    assert hazard((np.array([front + 2.0, 0.0]), np.zeros(2)))  # standing in the path
    assert not hazard((np.array([front + 2.0, 4.0]), np.zeros(2)))  # standing well beside it
    # Walking into the path so as to meet the car there.
    assert hazard((np.array([front + 1.5, 3.0]), np.array([0.0, -1.2])))
    # Walking along beside the car, away from its path.
    assert not hazard((np.array([front + 1.0, 3.0]), np.array([0.0, 1.2])))
    # Crossing far ahead long before the car gets there (it has left the path 2 s before the car arrives).
    assert not hazard((np.array([9.5, -0.3]), np.array([0.0, -1.5])))
    # A pedestrian that has just stopped next to the path counts with the velocity it walked at.
    obs = _obs_peds([(np.array([front + 1.0, 1.6]), np.array([0.0, -1.0]))])
    obs[0, -1, 2:4] = 0.0
    assert guard.hazard(obs, ego, swept, times)


def _yield_episode(scenario: str, seed: int, ped_speed: float, yield_path: str = "plan"):
    """Put one pedestrian that walks into the expert's path and stands there for 3 s."""
    env = _env(scenario, max_pedestrians=1)
    obs, _ = env.reset(seed=seed)
    u = env.unwrapped
    config = ExpertConfig(yielding=YieldConfig(path=yield_path))
    expert = ParkingExpert(config, snap=True)
    expert.reset(env)
    path = expert.tracker.path
    # The first point of the path 5 m away from the start (rear-axle path -> car body centre), crossed at
    # right angles: the pedestrian walks into the path ahead of the car, not into the car.
    far = np.hypot(path.x - path.x[0], path.y - path.y[0]) > 5.0
    k = int(np.argmax(far))
    assert far[k], "pick a seed whose path leads more than 5 m away from the start"
    cx, cy, cyaw = rear_to_centre(path.x[k], path.y[k], path.yaw[k], PARAMS.rear_axle_offset)
    normal = np.array([-math.sin(cyaw), math.cos(cyaw)])
    centre = np.array([cx, cy])
    ped = Pedestrian(
        behaviour="pause",
        start=centre + 3.0 * normal,
        end=centre - 3.0 * normal,
        speed=ped_speed,
        start_time=0.0,
        pause_at=0.5,
        pause_duration=3.0,
    )
    u.pedestrians = [ped]
    log = []
    while True:
        action = expert.act(obs)
        obs, _, terminated, truncated, info = env.step(action)
        rear = centre_to_rear(u.ego.x, u.ego.y, u.ego.yaw, PARAMS.rear_axle_offset)
        half = PARAMS.length / 2
        d = box_sdf(
            ped.position[None],
            np.array([rear]),
            PARAMS.rear_axle_offset - half,
            PARAMS.rear_axle_offset + half,
            PARAMS.width / 2,
        )
        gap = float(d[0, 0]) - PEDESTRIAN_RADIUS if ped.active else np.inf
        log.append((u.time, u.ego.speed, gap, ped.paused, ped.active))
        if terminated or truncated:
            return info, log, expert


@pytest.mark.parametrize(
    "scenario,seed,yield_path",
    [
        ("perpendicular", 2, "plan"),
        ("parallel", 3, "plan"),
        ("perpendicular", 2, "arc"),
        ("parallel", 3, "arc"),
    ],
)
def test_expert_yields_to_a_pedestrian_in_its_path_then_resumes(
    scenario: str, seed: int, yield_path: str
) -> None:
    info, log, expert = _yield_episode(scenario, seed, ped_speed=1.0, yield_path=yield_path)
    t, v, gap, paused, active = (np.array(c, dtype=float) for c in zip(*log, strict=True))
    assert not info["is_collision"], info
    assert info["is_success"], info
    # It braked to a stop and stood still, short of the pedestrian, while the pedestrian stood in its path ...
    standing_in_path = (paused > 0.5) & (paused < 3.0) & (active > 0)
    assert standing_in_path.any()
    assert np.all(np.abs(v[standing_in_path]) < 0.05)
    assert gap[standing_in_path].min() > 0.5
    assert expert.holds > 0
    # ... kept a clear gap all along ...
    assert gap.min() > 0.1
    # ... and drove on once the pedestrian had gone.
    after = t > t[standing_in_path].max()
    assert np.abs(v[after]).max() > 0.5


# ---------------------------------------------------------------------------------------------- closed loop
@pytest.mark.parametrize("scenario", ["perpendicular", "parallel"])
def test_expert_sweep_with_pedestrians(scenario: str) -> None:
    """A small seed sweep with pedestrians and snapped controls: every episode parks, none collides."""
    records = run_expert_episodes(scenario, episodes=8, seed=0, max_pedestrians=4, snap=True)
    s = summarize(records)
    assert s["collision_rate"] == 0.0, s["failures"]
    assert s["success_rate"] == 100.0, s["failures"]
    assert s["within_target"] == 100.0, s["imprecise"]
    # Speed is measured by bench/bench_expert.py beside the world's own step, not asserted here (noisy machines).


def test_expert_parks_beside_a_lane_end_planter() -> None:
    """Training slots with a planter closing the lane ahead (the held-out slot 5's geometry) or behind: the expert
    parks them, so a recording with ``--lane-end-prob`` shows the policy that geometry."""
    records = run_expert_episodes(
        "parallel",
        episodes=6,
        seed=0,
        slot_split="train",
        env_kwargs={"layout_kwargs": {"par_lane_end_prob": 0.5}},
    )
    s = summarize(records)
    assert s["collision_rate"] == 0.0, s["failures"]
    assert s["success_rate"] == 100.0, s["failures"]


def test_expert_actions_are_snapped_to_the_bins() -> None:
    env = _env("perpendicular", max_pedestrians=0)
    obs, _ = env.reset(seed=1)
    expert = ParkingExpert(snap=True)
    expert.reset(env)
    tb, st, rv = (np.asarray(v) for v in DEFAULT_ACTION_BINS.axis_values())
    for _ in range(60):
        a = expert.act(obs)
        assert a.shape == (3,) and a.dtype == np.float32
        assert np.min(np.abs(tb - a[0])) < 1e-6 and np.min(np.abs(st - a[1])) < 1e-6 and a[2] in rv
        obs, *_ = env.step(a)


def test_cli_prints_the_figures(capsys) -> None:
    assert cli_main(["--scenario", "both", "--episodes", "2", "--seed", "10", "--max-pedestrians", "0"]) == 0
    out = capsys.readouterr().out
    for key in (
        "perpendicular",
        "parallel",
        "SR",
        "CR",
        "PE",
        "OE",
        "within 0.5 m",
        "parking time",
        "planning",
    ):
        assert key in out


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["perpendicular", "parallel"])
def test_expert_large_sweep(scenario: str) -> None:
    records = run_expert_episodes(scenario, episodes=100, seed=1000, max_pedestrians=0, snap=True)
    s = summarize(records)
    assert s["success_rate"] >= 99.0 and s["collision_rate"] == 0.0, s["failures"]
    assert s["within_target"] >= 95.0, s["imprecise"]


def _drive_without_pedestrians(
    scenario: str, seed: int, **tracker: object
) -> tuple[list[np.ndarray], list[float], bool]:
    """One expert episode without pedestrians (no yielding) with ``TrackerConfig`` fields overridden: per step the
    action and the speed it acted on, and whether the episode parked."""
    from dataclasses import replace

    from gym_parking.expert.expert import ExpertConfig

    base = ExpertConfig()
    config = replace(base, tracker=replace(base.tracker, **tracker))
    env = _env(scenario, max_pedestrians=0)
    obs, _ = env.reset(seed=seed)
    expert = ParkingExpert(config, snap=True)
    expert.reset(env)
    actions, speeds = [], []
    while True:
        actions.append(expert.act(obs))
        speeds.append(float(obs["agent_pos"][0]))
        obs, _, terminated, truncated, info = env.step(actions[-1])
        if terminated or truncated:
            return actions, speeds, bool(info["is_success"])


def _standstill_brake_frames(scenario: str, seed: int, rolling_start: bool) -> tuple[int, bool]:
    """Frames braking at a standstill without pedestrians, and whether the episode parked."""
    actions, speeds, parked = _drive_without_pedestrians(scenario, seed, rolling_start=rolling_start)
    return sum(int(abs(v) < 0.05 and a[0] <= -1.0) for a, v in zip(actions, speeds, strict=True)), parked


@pytest.mark.parametrize("scenario", ["perpendicular", "parallel"])
def test_rolling_start_cuts_standstill_braking(scenario: str) -> None:
    """The rolling start (the default) removes most standstill pre-steer frames and still parks."""
    rolling, parked = _standstill_brake_frames(scenario, 3, rolling_start=True)
    waiting, parked_waiting = _standstill_brake_frames(scenario, 3, rolling_start=False)
    assert parked and parked_waiting
    assert rolling < waiting, (rolling, waiting)


@pytest.mark.parametrize("scenario", ["perpendicular", "parallel"])
def test_shift_and_go_never_brakes_at_a_standstill_before_the_final_stop(scenario: str) -> None:
    """With ``shift_and_go`` (the default) and no pedestrians, every standing brake frame is part of the final
    standstill in the slot; without it, each gear change adds standing brake frames (the stall-prone labels)."""
    for seed in (3, 5):
        counts = {}
        for flag in (True, False):
            actions, speeds, parked = _drive_without_pedestrians(scenario, seed, shift_and_go=flag)
            assert parked, (scenario, seed, flag)
            held = [abs(v) < 0.05 and a[0] <= 0.0 for a, v in zip(actions, speeds, strict=True)]
            final = len(held)
            while final > 0 and held[final - 1]:
                final -= 1
            counts[flag] = sum(held[:final])
            if flag:
                reverse = np.array([a[2] for a in actions])
                assert (reverse[1:] != reverse[:-1]).any(), "the plan should change gear at least once"
        assert counts[True] == 0, counts
        assert counts[False] > 0, counts


def test_a_failed_replan_brakes_instead_of_crashing(monkeypatch) -> None:
    """Off its path at a standstill the expert re-plans; when no path is found it must hold, not raise (a DAgger
    policy can drive the car where the planner cannot leave)."""
    from gym_parking.expert.controller import TrackerOutput

    env = gym.make("gym_parking/Perpendicular-v0", use_cameras=False, render_mode=None)
    obs, _ = env.reset(seed=4)
    expert = ParkingExpert(snap=True)
    expert.reset(env)
    monkeypatch.setattr(expert.tracker, "step", lambda *a, **k: TrackerOutput(0.5, 0.0, False, False, True))

    def no_path(rear) -> bool:
        expert.tracker = None
        return False

    monkeypatch.setattr(expert, "_plan_from", no_path)
    action = expert.act(obs)
    assert expert.replans == 1 and expert.tracker is None
    assert action[0] == -1.0
    assert expert.act(obs)[0] == -1.0  # and keeps holding
    env.close()


def test_wrong_gear_to_brake_only_touches_a_gear_change_asked_for_while_moving() -> None:
    p = VehicleParams()
    moving, standing = 1.0, 0.5 * p.standstill_speed
    # Moving forward in forward gear, the label wants reverse with throttle: a full brake in forward gear.
    assert wrong_gear_to_brake((0.6, 0.3, 1.0), 0, moving, p) == (-1.0, 0.3, 0.0)
    # Rolling backwards in reverse gear, the label wants forward: a full brake in reverse gear.
    assert wrong_gear_to_brake((0.6, -1.0, 0.0), 1, -moving, p) == (-1.0, -1.0, 1.0)
    # At a standstill the gear engages this step: shift and go is kept.
    assert wrong_gear_to_brake((0.6, 0.3, 1.0), 0, standing, p) == (0.6, 0.3, 1.0)
    # In the engaged gear nothing changes, moving or not.
    assert wrong_gear_to_brake((0.4, 0.1, 0.0), 0, moving, p) == (0.4, 0.1, 0.0)
    assert wrong_gear_to_brake((0.4, 0.1, 1.0), 1, -moving, p) == (0.4, 0.1, 1.0)


def _drive_on_past_the_first_gear_change(
    scenario: str, config: ExpertConfig, seed: int = 3
) -> tuple[list[tuple[float, float, int, str, int]], dict]:
    """A DAgger-like driver that keeps driving where the expert shifts (8 steps of throttle in the engaged gear),
    then follows the expert. Asserts the labels never ask for the other gear at speed; returns the moving frames
    of those 8 steps as (pedal, reverse label, engaged gear, reason, re-plans since the drive-on began) and the
    final info."""
    env = _env(scenario, max_pedestrians=0)
    obs, _ = env.reset(seed=seed)
    expert = ParkingExpert(config, snap=True)
    expert.reset(env)
    p = VehicleParams()
    override, seen, replans_before = 0, [], 0
    for _ in range(400):
        label = expert.act(obs)
        speed, gear = float(obs["agent_pos"][0]), int(round(float(obs["agent_pos"][3])))
        if abs(speed) >= p.standstill_speed and (label[2] > 0.5) != (gear == 1):
            raise AssertionError(f"label {label} asks for the other gear at speed {speed:.2f} m/s")
        if override == 0 and not seen and abs(speed) < p.standstill_speed and (label[2] > 0.5) != (gear == 1):
            # The expert shifts here: drive on in the engaged gear for 8 steps instead.
            override, replans_before = 8, expert.replans
        if override > 0:
            if abs(speed) >= p.standstill_speed:
                seen.append(
                    (
                        float(label[0]),
                        float(label[2]),
                        gear,
                        expert.last_reason,
                        expert.replans - replans_before,
                    )
                )
            action = np.array([0.5, label[1], float(gear == 1)], dtype=np.float32)
            override -= 1
        else:
            action = label
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    env.close()
    return seen, info


@pytest.mark.parametrize("scenario", ["perpendicular", "parallel"])
def test_expert_label_brakes_when_a_driver_drives_on_past_its_gear_change(scenario: str) -> None:
    """The expert's labels on the frames after a gear change a policy drove on past ask for a full brake in the
    engaged gear, never for a throttle in a gear that cannot engage while moving; with ``brake_before_shift``
    off (the labels before session 18) they do."""
    seen, _ = _drive_on_past_the_first_gear_change(scenario, ExpertConfig())
    assert seen, "no gear change to drive on past"
    assert all(pedal == -1.0 and rev == float(gear == 1) for pedal, rev, gear, _, _ in seen), seen
    with pytest.raises(AssertionError, match="other gear"):
        _drive_on_past_the_first_gear_change(scenario, replace(ExpertConfig(), brake_before_shift=False))


def test_flying_start_follows_a_fresh_path_on_the_move_only_in_its_direction() -> None:
    """A tracker on a path planned from a moving car (``flying_start``) drives on when the car rolls along the
    first segment in its gear; rolling the other way, or without a flying start, it brakes at the segment start."""
    from gym_parking.expert.controller import TRACKER_REASONS, PathTracker
    from gym_parking.expert.geometry import Primitive, sample_primitives

    p = VehicleParams()
    forward = sample_primitives((0.0, 0.0, 0.0), [Primitive(0.0, 1, 5.0), Primitive(0.0, -1, 2.0)])
    on_the_move = PathTracker(forward, p, flying_start=True).step((0.0, 0.0, 0.0), 1.0, 0.0, 0)
    assert on_the_move.reason == "track" and on_the_move.pedal > -1.0 and not on_the_move.reverse
    standing_start = PathTracker(forward, p).step((0.0, 0.0, 0.0), 1.0, 0.0, 0)
    assert standing_start.reason == "start" and standing_start.pedal == -1.0
    # Rolling backwards in reverse gear onto a path that starts forward: brake first, even with a flying start.
    against = PathTracker(forward, p, flying_start=True).step((0.0, 0.0, 0.0), -1.0, 0.0, 1)
    assert against.reason == "start" and against.pedal == -1.0
    # Only the first segment may start on the move.
    tracker = PathTracker(forward, p, flying_start=True)
    tracker.seg, tracker.idx, tracker.moving = 1, tracker.segments[1][0], False
    x, y, yaw = forward.x[tracker.idx], forward.y[tracker.idx], forward.yaw[tracker.idx]
    assert tracker.step((float(x), float(y), float(yaw)), -1.0, 0.0, 1).reason == "start"
    assert {on_the_move.reason, standing_start.reason} <= set(TRACKER_REASONS)


def test_expert_label_reasons_when_it_drives_alone() -> None:
    """``last_reason`` names every label; the expert alone never brakes for a gear change on the move nor
    strays off its limits, and its episode ends with the path driven."""
    env = _env("parallel", max_pedestrians=0)
    obs, _ = env.reset(seed=3)
    expert = ParkingExpert(snap=True)
    expert.reset(env)
    reasons = []
    for _ in range(400):
        action = expert.act(obs)
        reasons.append(expert.last_reason)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    env.close()
    assert info["is_success"]
    assert set(reasons) <= {"track", "start", "stop", "finished", "yield"}, set(reasons)
    assert {"track", "stop"} <= set(reasons)


def _steer_off_then_follow(seed: int, replan_while_moving: bool) -> list[tuple[float, str, int]]:
    """Perpendicular episode where a driver steers against the expert's label on its first 30 moving steps (the
    car leaves the path while it moves), then follows the expert; returns (pedal, reason, re-plans) per such step."""
    env = _env("perpendicular", max_pedestrians=0)
    obs, _ = env.reset(seed=seed)
    expert = ParkingExpert(replace(ExpertConfig(), replan_while_moving=replan_while_moving), snap=True)
    expert.reset(env)
    p = VehicleParams()
    seen = []
    for _ in range(400):
        label = expert.act(obs)
        speed, gear = float(obs["agent_pos"][0]), int(round(float(obs["agent_pos"][3])))
        assert not (abs(speed) >= p.standstill_speed and (label[2] > 0.5) != (gear == 1)), (label, speed)
        action = label
        if abs(speed) >= p.standstill_speed and len(seen) < 30:
            seen.append((float(label[0]), expert.last_reason, expert.replans))
            action = np.array([label[0], 1.0 if label[1] < 0.5 else -1.0, label[2]], dtype=np.float32)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    env.close()
    assert info["is_success"], info["termination"]
    return seen


@pytest.mark.parametrize("seed", [0, 2])
def test_replan_while_moving_relabels_a_drift_off_the_path(seed: int) -> None:
    """Off the deviation limits on the move, the old labeller brakes to a standstill and re-plans there; with
    ``replan_while_moving`` the expert re-plans at once and labels driving on along the fresh path (it slows to
    turn the wheel, never a full brake), and still never asks for the other gear at speed."""
    old = _steer_off_then_follow(seed, False)
    assert any(pedal == -1.0 and reason == "deviation" for pedal, reason, _ in old)
    new = _steer_off_then_follow(seed, True)
    assert not any(reason == "deviation" for _, reason, _ in new), new
    assert not any(pedal == -1.0 for pedal, _, _ in new), new
    assert new[-1][2] >= 2  # re-planned on the move, more than once


def test_replan_while_moving_keeps_the_brake_when_the_fresh_path_starts_the_other_way() -> None:
    """Driving on past a gear change, a fresh plan from the moving car starts the other way (back to the slot),
    so the label stays a full brake in the engaged gear, as without the option."""
    seen, info = _drive_on_past_the_first_gear_change(
        "perpendicular", replace(ExpertConfig(), replan_while_moving=True)
    )
    assert seen and info["is_success"]
    # Forward gear engaged (0.0), braking; no re-plan was kept on the move.
    assert all(
        pedal == -1.0 and rev == 0.0 and reason == "shift" and n == 0 for pedal, rev, _, reason, n in seen
    )


# ---------------------------------------------------------------------------------------------- yield paths
def test_arc_poses_straight_and_curved() -> None:
    straight = arc_poses((1.0, 2.0, math.pi / 2), -1, 0.0, 2.0)
    # reversing north-facing: south along x = 1, heading kept
    assert np.allclose(straight[:, 0], 1.0)
    assert np.allclose(straight[:, 1], [2.0, 1.5, 1.0, 0.5, 0.0])
    assert np.allclose(straight[:, 2], math.pi / 2)
    k = 0.2  # a 5 m radius left turn from the origin facing east: the centre is at (0, 5)
    arc = arc_poses((0.0, 0.0, 0.0), 1, k, 3.0)
    assert np.allclose(np.hypot(arc[:, 0], arc[:, 1] - 5.0), 5.0)
    assert np.allclose(arc[:, 2], k * np.arange(0.0, 3.01, 0.5))
    assert arc[1, 0] > 0 and arc[1, 1] > 0  # ahead and to the left
    chords = np.hypot(*np.diff(arc[:, :2], axis=0).T)  # 0.5 m of arc apart: chord 2 R sin(k s / 2)
    assert np.allclose(chords, 2 * 5.0 * math.sin(0.2 * 0.5 / 2))
    back = arc_poses((0.0, 0.0, 0.0), -1, k, 3.0)  # reversing with the wheel left: behind, to the left
    assert back[1, 0] < 0 and back[1, 1] > 0
    assert np.allclose(np.hypot(back[:, 0], back[:, 1] - 5.0), 5.0)


def test_creep_times() -> None:
    t = creep_times(0.0, 6.0, accel=1.5, cap=2.0)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    # 2 m/s is reached after 4 / 3 m (in 4 / 3 s); then at the cap
    assert t[-1] == pytest.approx(4 / 3 + (6.0 - 4 / 3) / 2.0)
    assert np.allclose(creep_times(2.0, 6.0, cap=2.0), np.arange(0.0, 6.01, 0.5) / 2.0)
    assert creep_times(-5.0, 1.0, cap=2.0)[-1] == pytest.approx(0.5)  # faster than the cap: the cap


def test_yield_path_is_checked_and_set_from_a_dict() -> None:
    with pytest.raises(ValueError, match="YieldConfig.path"):
        YieldConfig(path="corridor")
    cfg = expert_config_from_dict({"yielding": {"path": "arc"}, "max_replans": 6})
    assert cfg.yielding.path == "arc" and cfg.max_replans == 6
    assert cfg.yielding.lookahead == YieldConfig().lookahead  # the rest is the default
    with pytest.raises(ValueError, match="no field"):
        expert_config_from_dict({"yielding": {"pathh": "arc"}})


def test_arc_guard_checks_the_cars_own_arc_not_the_plan() -> None:
    """Standing with the wheel straight: a walker standing just ahead holds the arc guard in forward gear and
    not in reverse; the plan guard follows the plan whichever way the car's arc goes."""
    env = _env("perpendicular", max_pedestrians=1)
    obs, _ = env.reset(seed=2)
    arc = ParkingExpert(ExpertConfig(yielding=YieldConfig(path="arc")))
    arc.reset(env)
    rear = (0.0, 0.0, 0.0)
    fwd, t_fwd = arc._yield_path(rear, 0.0, 0.0, reverse=False)
    back, _ = arc._yield_path(rear, 0.0, 0.0, reverse=True)
    assert np.all(fwd[1:, 0] > 0) and np.all(back[1:, 0] < 0) and np.allclose(fwd[:, 1], 0.0)
    assert np.allclose(t_fwd, creep_times(0.0, YieldConfig().lookahead))
    both = ParkingExpert(ExpertConfig(yielding=YieldConfig(path="plan_or_arc")))
    both.reset(env)
    poses, times = both._yield_path(rear, 0.0, 0.0, reverse=False)
    plan_poses, _ = both._swept(rear, 0.0)
    assert len(poses) == len(plan_poses) + len(fwd) == len(times)


def test_speed_limit_pedal_is_the_trackers_law() -> None:
    cfg = ExpertConfig().tracker
    # Above the limit a brake, below it a throttle, in either direction of motion; clamped to the pedal's range.
    assert speed_limit_pedal(2.0, 1.0, PARAMS, cfg) == pytest.approx(-cfg.speed_gain / PARAMS.max_brake)
    assert speed_limit_pedal(-2.0, 1.0, PARAMS, cfg) == pytest.approx(-cfg.speed_gain / PARAMS.max_brake)
    assert speed_limit_pedal(0.8, 1.0, PARAMS, cfg) == pytest.approx(0.2 * cfg.speed_gain / PARAMS.max_accel)
    assert speed_limit_pedal(1.0, 1.0, PARAMS, cfg) == 0.0
    assert speed_limit_pedal(9.0, 1.0, PARAMS, cfg) == -1.0


def _drive_lane_end(config: ExpertConfig, seed: int) -> tuple[list[tuple[float, float, float, str]], dict]:
    """(speed, pedal, distance of the centre to the slot centre, reason) of each step of a street episode with the
    planter closing the lane, without pedestrians, and the last info."""
    env = _env("parallel", max_pedestrians=0, layout_kwargs={"par_lane_end_prob": 1.0})
    obs, _ = env.reset(seed=seed)
    expert = ParkingExpert(config, snap=True)
    expert.reset(env)
    t = env.unwrapped.scene.target
    steps = []
    for _ in range(300):
        action = expert.act(obs)
        e = env.unwrapped.ego
        steps.append(
            (
                float(obs["agent_pos"][0]),
                float(action[0]),
                math.hypot(e.x - t.x, e.y - t.y),
                expert.last_reason,
            )
        )
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    env.close()
    return steps, info


def test_obstacle_slow_speed_caps_the_experts_pedal_near_obstacles_and_still_parks() -> None:
    """``ExpertConfig.obstacle_slow_speed``: near the planter and the parked cars the pedal is at most the speed
    law's (snapped to the bins), never within the goal radius; the car drives slower and still parks. Off, no step
    is limited."""
    cfg = ExpertConfig(obstacle_slow_speed=1.0)
    free, info_free = _drive_lane_end(ExpertConfig(), seed=3)
    slow, info_slow = _drive_lane_end(cfg, seed=3)
    assert info_free["is_success"] and info_slow["is_success"]
    assert "slow" not in {r for *_, r in free}
    limited = [(v, pedal, d) for v, pedal, d, r in slow if r == "slow"]
    assert len(limited) >= 5
    for v, pedal, d in limited:
        law = DEFAULT_ACTION_BINS.snap(np.array([speed_limit_pedal(v, 1.0, PARAMS, cfg.tracker), 0.0, 0.0]))[
            0
        ]
        assert pedal <= law + 1e-6
        assert d > cfg.obstacle_slow_goal_radius
    for bad in (
        {"obstacle_slow_speed": -1.0},
        {"obstacle_slow_speed": float("nan")},
        {"obstacle_slow_lookahead": 0.0},
    ):
        with pytest.raises(ValueError, match=next(iter(bad))):
            ExpertConfig(**bad)
    # Seed 3 reverses in at almost 2 m/s: the law brakes it down to the limit and holds it there; the run is longer.
    assert min(pedal for _, pedal, _ in limited) < 0.0
    assert max(abs(v) for v, *_ in limited[10:]) <= 1.05
    assert len(slow) > len(free)
