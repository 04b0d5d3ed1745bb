"""Kinematics, layout, pedestrians, collisions and the success/timeout logic of the parking world."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import gym_parking
from gym_parking.env import ParkingEnv, slot_errors
from gym_parking.layout import PLANTER_COLOUR, LayoutOptions, Scene, make_scene, sample_start, split_slots
from gym_parking.pedestrians import Pedestrian, PedestrianTracker, PedestrianTraffic, step_pedestrian
from gym_parking.vehicle import FORWARD, REVERSE, VehicleParams, VehicleState, step_vehicle


def _drive(state: VehicleState, tb: float, steer: float, gear: int, seconds: float, params: VehicleParams):
    dt = 1.0 / 30.0
    for _ in range(int(round(seconds / dt))):
        state = step_vehicle(state, tb, steer, gear, dt, params)
    return state


def test_turning_radius_matches_bicycle_model() -> None:
    params = VehicleParams()
    s = VehicleState(speed=1.0)
    # Full left lock at a steady speed: the rear axle runs on a circle of radius L / tan(max_steer).
    pts = []
    for _ in range(600):
        s = step_vehicle(s, 0.05, 1.0, FORWARD, 1 / 30, params)
        rx = s.x - params.rear_axle_offset * math.cos(s.yaw)
        ry = s.y - params.rear_axle_offset * math.sin(s.yaw)
        pts.append((rx, ry))
    pts = np.array(pts[100:])  # after the steering rate limit has reached full lock
    # Fit a circle (algebraic least squares).
    a = np.c_[2 * pts, np.ones(len(pts))]
    b = (pts**2).sum(1)
    cx, cy, c = np.linalg.lstsq(a, b, rcond=None)[0]
    radius = math.sqrt(c + cx**2 + cy**2)
    assert radius == pytest.approx(params.min_turning_radius, rel=0.01)
    assert params.min_turning_radius == pytest.approx(2.9 / math.tan(math.radians(35)), rel=1e-9)


def test_speed_limits_and_braking() -> None:
    p = VehicleParams()
    s = _drive(VehicleState(), 1.0, 0.0, FORWARD, 5.0, p)
    assert s.speed == pytest.approx(p.max_speed_forward)
    s = _drive(s, -1.0, 0.0, FORWARD, 2.0, p)
    assert s.speed == 0.0  # the brake stops the car and never pushes it backwards
    r = _drive(VehicleState(gear=REVERSE), 1.0, 0.0, REVERSE, 5.0, p)
    assert r.speed == pytest.approx(-p.max_speed_reverse)
    assert r.x < 0


def test_gear_change_only_at_standstill() -> None:
    p = VehicleParams()
    s = _drive(VehicleState(), 1.0, 0.0, FORWARD, 1.0, p)
    assert s.speed > 1.0
    s2 = step_vehicle(s, 0.5, 0.0, REVERSE, 1 / 30, p)
    assert s2.gear == FORWARD and s2.speed > s.speed  # still in drive, throttle still pushes forward
    s3 = _drive(s, -1.0, 0.0, REVERSE, 2.0, p)  # brake to a stop while asking for reverse
    assert s3.speed == 0.0 and s3.gear == REVERSE
    s4 = _drive(s3, 1.0, 0.0, REVERSE, 1.0, p)
    assert s4.speed < 0


def test_steering_rate_limit() -> None:
    p = VehicleParams()
    s = step_vehicle(VehicleState(), 0.0, 1.0, FORWARD, 0.1, p)
    assert s.steer == pytest.approx(p.max_steer_rate * 0.1)


def test_slot_splits_and_layout_counts() -> None:
    assert split_slots(64, "train") == list(range(0, 64, 2))
    assert split_slots(64, "eval") == list(range(1, 64, 2))
    rng = np.random.default_rng(3)
    perp = make_scene(LayoutOptions(scenario="perpendicular", slot_split="eval"), rng)
    assert len(perp.slots) == 64 and perp.target.index % 2 == 1
    par = make_scene(LayoutOptions(scenario="parallel"), rng)
    assert len(par.slots) == 6
    # The target slot stays empty: no parked car centre lies inside it.
    for scene in (perp, par):
        t = scene.target
        for b in scene.boxes:
            if b.kind == "vehicle":
                lon, lat, _, _ = slot_errors(b.x, b.y, b.yaw, t.x, t.y, t.yaw, True)
                assert abs(lon) > t.length / 2 or abs(lat) > t.width / 2


def test_lane_end_planters_close_the_street_beside_the_target() -> None:
    fixed = LayoutOptions(scenario="parallel", slot_split="train")
    # Off (the protocol's street): the scene is exactly the one without the option, draw for draw.
    a = make_scene(fixed, np.random.default_rng(5))
    b = make_scene(
        LayoutOptions(scenario="parallel", slot_split="train", par_lane_end_prob=0.0),
        np.random.default_rng(5),
    )
    assert a.boxes == b.boxes and a.lines == b.lines
    closed = LayoutOptions(scenario="parallel", par_lane_end_prob=1.0)
    sides = set()
    for seed in range(24):
        target = seed % 6
        scene = make_scene(closed, np.random.default_rng(seed), target_index=target)
        t = scene.target
        planters = [p for p in scene.boxes if p.color == PLANTER_COLOUR]
        assert len(planters) in (2, 3)  # the two street-end planters stay; at most one more
        lane = scene.lines[0]
        if len(planters) == 2:  # the coin chose the side where the street's own end already is
            assert target in (0, 5)
            continue
        p = planters[2]
        ahead = p.x > t.x
        sides.add((target, ahead))
        # The planter touches the target slot's front (rear) edge and covers the kerbside lane to the street's end.
        edge = t.x + (t.length / 2 if ahead else -t.length / 2)
        assert abs((p.x - p.length / 2 if ahead else p.x + p.length / 2) - edge) < 1e-9
        assert p.y - p.width / 2 == 0.0 and p.y + p.width / 2 == t.width
        # No parked car on the covered slots, and the lane's line ends at the planter.
        for v in scene.boxes:
            if v.kind == "vehicle":
                assert (v.x < edge) if ahead else (v.x > edge)
        assert abs((lane[1][0] if ahead else lane[0][0]) - edge) < 1e-9
    assert {a for _, a in sides} == {True, False}
    with pytest.raises(ValueError, match="par_lane_end_prob"):
        LayoutOptions(scenario="parallel", par_lane_end_prob=1.5)


def test_lane_end_side_forces_the_planter_ahead_and_keeps_the_rest_of_the_scene() -> None:
    def planter_side(opts: LayoutOptions, seed: int, target: int) -> tuple[str, Scene]:
        scene = make_scene(opts, np.random.default_rng(seed), target_index=target)
        extra = [p for p in scene.boxes if p.color == PLANTER_COLOUR][2:]
        side = "none" if not extra else ("ahead" if extra[0].x > scene.target.x else "behind")
        return side, scene

    coin = LayoutOptions(scenario="parallel", par_lane_end_prob=1.0)
    coin_sides = set()
    for seed in range(16):
        for target in (0, 2, 4):  # the training slots: none is the street's last, so "ahead" always fits
            side, scene = planter_side(coin, seed, target)
            coin_sides.add(side)
            ahead_side, ahead = planter_side(
                LayoutOptions(scenario="parallel", par_lane_end_prob=1.0, par_lane_end_side="ahead"),
                seed,
                target,
            )
            assert ahead_side == "ahead"
            if side == "ahead":  # the coin agreed: the scene is the same, box for box
                assert ahead.boxes == scene.boxes
            front = (
                ahead.target.x + ahead.target.length / 2
            )  # the target's front edge, where the planter starts
            assert all(b.x < front for b in ahead.boxes if b.kind == "vehicle")  # nobody parks on the planter
            behind_side, _ = planter_side(
                LayoutOptions(scenario="parallel", par_lane_end_prob=1.0, par_lane_end_side="behind"),
                seed,
                target,
            )
            assert behind_side == ("none" if target == 0 else "behind")
    assert coin_sides >= {"ahead", "behind"}
    with pytest.raises(ValueError, match="par_lane_end_side"):
        LayoutOptions(scenario="parallel", par_lane_end_prob=1.0, par_lane_end_side="left")


def _slot_ahead(pose: tuple[float, float, float], slot_x: float) -> bool:
    """Whether the slot centre lies ahead of the car along its (lane-aligned) heading."""
    x, _, yaw = pose
    return (slot_x - x) * math.cos(yaw) > 0


@pytest.mark.parametrize("scenario", ["perpendicular", "parallel"])
def test_start_side_forces_the_slot_ahead_or_behind(scenario: str) -> None:
    params = VehicleParams()
    opts = LayoutOptions(scenario=scenario)
    counts = {"any": 0, "ahead": 0, "behind": 0}
    n = 200
    for seed in range(n):
        scene = make_scene(opts, np.random.default_rng(seed))
        t = scene.target
        poses = {
            side: sample_start(scene, np.random.default_rng(10_000 + seed), params, (6.5, 8.5), side)
            for side in counts
        }
        for side, pose in poses.items():
            counts[side] += _slot_ahead(pose, t.x)
            assert 6.5 - 1e-9 <= math.hypot(pose[0] - t.x, pose[1] - t.y) <= 8.5 + 1e-9 or (
                # a distance inside the lateral offset is pushed out to it + 0.5 m (as in the world's sampler)
                abs(math.hypot(pose[0] - t.x, pose[1] - t.y) - (abs(pose[1] - t.y) + 0.5)) < 1e-9
            )
        # The same draws whatever the side: the lot keeps the car's place and turns it, the street keeps the
        # distance along the lane and puts the car before or past the slot.
        if scenario == "perpendicular":
            assert poses["ahead"][:2] == poses["behind"][:2] == poses["any"][:2]
            assert abs(abs(poses["ahead"][2] - poses["behind"][2]) - math.pi) < 1e-12
        else:
            assert all(p[2] == 0.0 for p in poses.values())
            assert abs(poses["ahead"][0] - t.x) == pytest.approx(abs(poses["behind"][0] - t.x))
    assert counts["ahead"] == n and counts["behind"] == 0
    # The world's own mixture: the lot 50 / 50, the street 30 % ahead.
    share = counts["any"] / n
    assert (0.4 < share < 0.6) if scenario == "perpendicular" else (0.2 < share < 0.4)
    with pytest.raises(ValueError, match="start side"):
        sample_start(scene, np.random.default_rng(0), params, side="left")


def test_env_start_options_are_checked_and_applied() -> None:
    env = ParkingEnv(use_cameras=False, render_mode=None, start_distance=(6.5, 8.5), start_side="ahead")
    for seed in range(5):
        env.reset(seed=seed)
        assert _slot_ahead((env.ego.x, env.ego.y, env.ego.yaw), env.scene.target.x)
    # The parked cars of a seed do not depend on the start options.
    plain = ParkingEnv(use_cameras=False, render_mode=None)
    plain.reset(seed=3)
    env.reset(seed=3)
    assert plain.scene.boxes == env.scene.boxes
    with pytest.raises(ValueError, match="start_side"):
        ParkingEnv(use_cameras=False, render_mode=None, start_side="sideways")
    with pytest.raises(ValueError, match="start_distance"):
        ParkingEnv(use_cameras=False, render_mode=None, start_distance=(5.0, 4.0))
    with pytest.raises(ValueError, match="start_distance"):
        ParkingEnv(use_cameras=False, render_mode=None, start_distance=(float("nan"), 4.0))


def test_invalid_options_fail_at_construction() -> None:
    with pytest.raises(ValueError, match="scenario"):
        ParkingEnv(scenario="diagonal")
    with pytest.raises(ValueError, match="max_pedestrians"):
        ParkingEnv(max_pedestrians=-1)
    with pytest.raises(ValueError, match="image_size"):
        ParkingEnv(image_size=0)
    with pytest.raises(ValueError, match="slot_split"):
        ParkingEnv(slot_split="test")


def test_bad_actions_raise_clear_errors() -> None:
    env = ParkingEnv(use_cameras=False, render_mode=None)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(2))
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(np.array([0.0, np.inf, 0.0]))
    # Out-of-range values are clipped, not rejected.
    env.step(np.array([5.0, -3.0, 0.0]))
    assert env.unwrapped.ego.steer <= 0.0


def _env_with_empty_lot(**kw) -> ParkingEnv:
    env = ParkingEnv(use_cameras=False, render_mode=None, max_pedestrians=0, occupancy=(0.0, 0.0), **kw)
    return env


def test_drive_into_parked_car_is_a_collision() -> None:
    env = ParkingEnv(use_cameras=False, render_mode=None, max_pedestrians=0, occupancy=(1.0, 1.0))
    env.reset(seed=1)
    t = env.scene.target
    # Pick the slot next to the target (occupied at occupancy 1) and put the ego in front of its car, facing it.
    neighbour = env.scene.slots[t.index + 1 if t.index % 16 != 15 else t.index - 1]
    yaw = neighbour.yaw + math.pi  # pointing into the slot
    start = (
        neighbour.x + math.cos(neighbour.yaw) * 6.0,
        neighbour.y + math.sin(neighbour.yaw) * 6.0,
        yaw,
    )
    env.reset(seed=1, options={"start_pose": start})
    info = {}
    for _ in range(100):
        _, reward, terminated, truncated, info = env.step(np.array([0.6, 0.0, 0.0]))
        if terminated or truncated:
            break
    assert info["termination"] == "collision" and info["is_collision"]
    assert "vehicle" in info["collided_with"]
    assert reward < -5


def test_drive_into_pedestrian_is_a_collision() -> None:
    env = _env_with_empty_lot()
    env.reset(seed=2)
    x, y, yaw = env.ego.x, env.ego.y, env.ego.yaw
    ahead = np.array([x + 6.0 * math.cos(yaw), y + 6.0 * math.sin(yaw)])
    # A pedestrian that stands still in the lane (speed 0), active from the start.
    env.pedestrians = [
        Pedestrian("along", ahead, ahead + np.array([0.0, 1.0]), 0.0, 0.0, 0.5, 0.0),
    ]
    env.world = type(env.world)(env.scene, env.params, 1)
    env.max_pedestrians = 1
    env.world.set_ego(x, y, yaw)
    env._update_pedestrians(0.0)
    info = {}
    for _ in range(100):
        _, _, terminated, truncated, info = env.step(np.array([0.5, 0.0, 0.0]))
        if terminated or truncated:
            break
    assert info["termination"] == "collision" and info["collided_with"] == ["pedestrian"]


def test_success_requires_holding_still_inside_tolerance() -> None:
    env = _env_with_empty_lot()
    env.reset(seed=4)
    t = env.scene.target
    # Put the car exactly in the slot, at rest: success after hold_time (1 s = 10 control steps).
    env.reset(seed=4, options={"start_pose": (t.x + 0.2, t.y, t.yaw + math.radians(3))})
    infos = []
    for _ in range(12):
        _, reward, terminated, _, info = env.step(np.array([-1.0, 0.0, 0.0]))
        infos.append(info)
        if terminated:
            break
    assert infos[-1]["is_success"] and infos[-1]["termination"] == "success"
    assert len(infos) == 10
    assert infos[-1]["position_error"] == pytest.approx(0.2, abs=1e-6)
    assert infos[-1]["orientation_error"] == pytest.approx(3.0, abs=1e-6)
    # Outside the lateral tolerance: never a success.
    env.reset(seed=4, options={"start_pose": (t.x + 0.9, t.y, t.yaw)})
    lat_err = abs(env.errors()[1])
    assert lat_err > 0.6
    for _ in range(15):
        _, _, terminated, _, info = env.step(np.array([-1.0, 0.0, 0.0]))
        assert not info["is_success"]


def test_either_heading_accepted_in_perpendicular_slot() -> None:
    lon, lat, pe, oe = slot_errors(0.0, 0.0, math.pi + 0.01, 0.0, 0.0, 0.0, either_heading=True)
    assert oe == pytest.approx(math.degrees(0.01))
    _, _, _, oe_strict = slot_errors(0.0, 0.0, math.pi + 0.01, 0.0, 0.0, 0.0, either_heading=False)
    assert oe_strict > 170


def test_timeout_truncates_at_30_seconds() -> None:
    env = _env_with_empty_lot()
    env.reset(seed=5)
    steps = 0
    while True:
        _, _, terminated, truncated, info = env.step(np.array([-1.0, 0.0, 0.0]))
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated and info["is_timeout"] and steps == 300
    assert info["elapsed_time"] == pytest.approx(30.0)


def test_same_seed_same_episode() -> None:
    def rollout(seed: int) -> list[np.ndarray]:
        env = ParkingEnv(use_cameras=False, render_mode=None, max_pedestrians=4)
        obs, _ = env.reset(seed=seed)
        out = [np.concatenate([obs["agent_pos"], obs["goal"], obs["pedestrians"].ravel()])]
        rng = np.random.default_rng(0)
        for _ in range(60):
            obs, *_ = env.step(rng.uniform([-1, -1, 0], [1, 1, 1]))
            out.append(np.concatenate([obs["agent_pos"], obs["goal"], obs["pedestrians"].ravel()]))
        return out

    a, b, c = rollout(11), rollout(11), rollout(12)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c, strict=True))


def test_pedestrian_waits_for_a_stopped_car_then_turns_back() -> None:
    ped = Pedestrian("cross", np.zeros(2), np.array([10.0, 0.0]), 1.0, 0.0, 0.5, 0.0)
    car_front = 4.0  # a standing car occupies x >= 4

    def gap(pos: np.ndarray) -> float:
        return car_front - pos[0] - 0.3

    t = 0.0
    for _ in range(int(10 / 0.1)):
        step_pedestrian(ped, t, 0.1, gap, ego_stopped=True)
        t += 0.1
    assert gap(ped.position) >= 0.0  # never walked into the standing car
    assert ped.direction < 0 or ped.done  # and turned back after waiting
    # A moving car is not respected.
    ped2 = Pedestrian("cross", np.zeros(2), np.array([10.0, 0.0]), 1.0, 0.0, 0.5, 0.0)
    for k in range(50):
        step_pedestrian(ped2, k * 0.1, 0.1, gap, ego_stopped=False)
    assert ped2.position[0] > car_front


def test_pedestrian_next_to_a_standing_car_can_walk_away() -> None:
    # Already within the standing clearance (the car stopped right beside it): steps away are allowed.
    ped = Pedestrian("cross", np.array([3.6, 0.0]), np.array([-5.0, 0.0]), 1.0, 0.0, 0.5, 0.0)

    def gap(pos: np.ndarray) -> float:
        return 4.0 - pos[0] - 0.3

    ped.active = True  # it appeared before the car stopped beside it
    for k in range(10):
        step_pedestrian(ped, k * 0.1, 0.1, gap, ego_stopped=True)
    assert ped.position[0] < 3.0 and ped.waited == 0.0


def test_pedestrian_does_not_appear_next_to_the_car() -> None:
    ped = Pedestrian("cross", np.zeros(2), np.array([10.0, 0.0]), 1.0, 0.0, 0.5, 0.0)
    near = {"gap": 1.0}
    for k in range(5):
        step_pedestrian(ped, k * 0.1, 0.1, lambda p: near["gap"], ego_stopped=False)
    assert not ped.active  # the car is within SPAWN_CLEARANCE: the walker waits, unseen
    near["gap"] = 5.0
    step_pedestrian(ped, 0.6, 0.1, lambda p: near["gap"], ego_stopped=False)
    assert ped.active


def test_pedestrian_observation_frames_and_mask() -> None:
    tracker = PedestrianTracker(max_count=2, history=10, dt=0.1)
    ped = Pedestrian("cross", np.array([5.0, 0.0]), np.array([5.0, 10.0]), 1.0, 0.0, 0.5, 0.0)
    for k in range(10):
        step_pedestrian(ped, k * 0.1, 0.1, lambda p: 10.0, ego_stopped=False)
        tracker.push([ped])
    # Ego at the origin heading +y: the pedestrian walks straight at it along the ego's +x axis... in ego frame
    # +y world is ego forward (+x), and world +x is ego right (-y).
    obs = tracker.observation(0.0, 0.0, math.pi / 2)
    assert obs.shape == (2, 10, 7)
    last = obs[0, -1]
    assert last[6] == 1.0
    assert last[0] == pytest.approx(ped.position[1], abs=1e-5) and last[1] == pytest.approx(-5.0, abs=1e-5)
    assert last[2] == pytest.approx(1.0, abs=1e-4) and last[3] == pytest.approx(0.0, abs=1e-4)
    assert np.all(obs[1] == 0.0)  # absent pedestrian: zeros with mask 0


def test_registered_ids_have_max_episode_steps() -> None:
    for gym_id in gym_parking.GYM_IDS.values():
        spec = gym.spec(gym_id)
        assert spec.max_episode_steps == gym_parking.MAX_EPISODE_STEPS


def test_pedestrian_traffic_option() -> None:
    # The default option is the world's: the same seed gives the same walkers as an env built without it.
    plain = ParkingEnv(use_cameras=False, render_mode=None)
    explicit = ParkingEnv(use_cameras=False, render_mode=None, pedestrian_traffic=PedestrianTraffic())
    busy = ParkingEnv(
        use_cameras=False,
        render_mode=None,
        pedestrian_traffic={"min_count": 3, "start_window_s": 5.0, "crossing_share": 1.0},
    )
    counts, busy_counts = [], []
    for seed in range(40):
        plain.reset(seed=seed)
        explicit.reset(seed=seed)
        busy.reset(seed=seed)
        a = [(p.behaviour, p.start_time, *p.start, *p.end) for p in plain.pedestrians]
        assert a == [(p.behaviour, p.start_time, *p.start, *p.end) for p in explicit.pedestrians]
        # The walkers are drawn last: the scene and the start do not depend on the traffic option.
        assert (busy.ego.x, busy.ego.y, busy.ego.yaw) == (plain.ego.x, plain.ego.y, plain.ego.yaw)
        assert busy.scene.target == plain.scene.target
        counts.append(len(plain.pedestrians))
        busy_counts.append(len(busy.pedestrians))
        assert all(0.0 <= p.start_time <= 5.0 for p in busy.pedestrians)
        # Every busy walker crosses (a crossing walker is "cross" or "pause", never "along").
        assert all(p.behaviour != "along" for p in busy.pedestrians)
    assert min(counts) == 0 and min(busy_counts) == 3 and max(busy_counts) == 4
    with pytest.raises(ValueError, match="min_pedestrians"):
        ParkingEnv(use_cameras=False, render_mode=None, pedestrian_traffic={"min_count": 5})
    with pytest.raises(ValueError, match="pedestrian_crossing_share"):
        ParkingEnv(use_cameras=False, render_mode=None, pedestrian_traffic={"crossing_share": -0.1})


def test_nearest_pedestrian_distance_ignores_absent_slots() -> None:
    from gym_parking.pedestrians import nearest_pedestrian_distance

    peds = np.zeros((3, 2, 7))
    peds[0, -1, :2], peds[0, -1, 6] = (3.0, 4.0), 1.0  # present, 5 m
    peds[1, -1, :2], peds[1, -1, 6] = (1.0, 0.0), 0.0  # absent, would be 1 m
    peds[2, 0, :2], peds[2, 0, 6] = (0.5, 0.0), 1.0  # present only in an older row
    assert float(nearest_pedestrian_distance(peds)) == 5.0
    assert float(nearest_pedestrian_distance(np.zeros((2, 2, 7)))) == float("inf")
    batch = np.stack([peds, np.zeros((3, 2, 7))])  # (N, K, H, 7)
    np.testing.assert_array_equal(nearest_pedestrian_distance(batch), [5.0, np.inf])
