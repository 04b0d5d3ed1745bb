"""The parking gymnasium environment."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .features import MAX_PEDESTRIANS, PED_FEATURES, PED_HISTORY
from .layout import (
    START_DISTANCE,
    LayoutOptions,
    Scene,
    check_start_options,
    make_scene,
    sample_start,
    split_slots,
)
from .pedestrians import PedestrianTracker, PedestrianTraffic, spawn_pedestrians, step_pedestrian
from .rig import BEV_CLASSES, CAMERA_NAMES, DEFAULT_RIG, BevSpec
from .vehicle import FORWARD, REVERSE, VehicleParams, VehicleState, step_vehicle, wrap_angle
from .world import CollisionWorld

TASK_DESCRIPTIONS = {
    "perpendicular": "Reverse into the perpendicular parking slot marked with a red T, yielding to pedestrians.",
    "parallel": "Parallel park in the kerbside slot marked with a red T, yielding to pedestrians.",
}


@dataclass(frozen=True)
class SuccessTolerance:
    """Success tolerances, E2E Parking's defaults."""

    longitudinal: float = 1.0
    """Largest |error| along the slot's long axis, m."""
    lateral: float = 0.6
    """Largest |error| across the slot, m."""
    yaw_deg: float = 10.0
    """Largest heading error, degrees."""
    stop_speed: float = 0.1
    """The car counts as stopped below this |v|, m/s."""
    hold_time: float = 1.0
    """It must stay stopped inside the tolerances this long, s."""


def slot_errors(
    x: float, y: float, yaw: float, slot_x: float, slot_y: float, slot_yaw: float, either_heading: bool
) -> tuple[float, float, float, float]:
    """Errors of a body-centre pose against a slot.

    Returns:
        (longitudinal m, lateral m, position error m = centre distance, orientation error deg). With
        ``either_heading`` the heading error is taken against the slot axis in either direction.
    """
    dx, dy = x - slot_x, y - slot_y
    c, s = math.cos(slot_yaw), math.sin(slot_yaw)
    lon = dx * c + dy * s
    lat = -dx * s + dy * c
    dyaw = abs(float(wrap_angle(yaw - slot_yaw)))
    if either_heading:
        dyaw = min(dyaw, math.pi - dyaw)
    return lon, lat, math.hypot(dx, dy), math.degrees(dyaw)


class ParkingEnv(gym.Env):
    """Park a car in a marked slot of a parking lot or street, with parked cars and moving pedestrians.

    The world is 2D (pymunk for contacts) with a 3D-extruded rendering for the four surround cameras.

    **Action** ``Box([-1, -1, 0], [1, 1, 1], (3,), float32)``: ``[throttle_brake, steer, reverse]``.
    ``throttle_brake`` > 0 accelerates in the engaged gear, < 0 brakes; ``steer`` is the steering command
    (+1 = full left lock, 35 deg); ``reverse`` > 0.5 requests reverse gear. A gear change only engages at a standstill.
    Values outside the box are clipped; a wrong shape or a NaN/inf raises ``ValueError``.

    **Observation** (dict):
    - ``pixels``: {front, rear, left, right} -> uint8 (H, W, 3) perspective images (when ``use_cameras``);
    - ``agent_pos``: float32 (4,) ego state [speed m/s (signed), acceleration m/s^2, steer rad, gear 0/1];
    - ``goal``: float32 (3,) target slot centre (x, y) and goal heading psi in the ego frame;
    - ``pedestrians``: float32 (K, H, 7) pedestrian history in the ego frame, oldest first: position (2),
      velocity (2), acceleration (2), mask (1); zeros with mask 0 where absent;
    - ``depth`` (option): float32 (4, H, W) per-camera z-depth in metres, camera order as ``pixels``;
    - ``bev`` (option): uint8 (5, rows, cols) ground-truth ego-centred BEV masks (``rig.BEV_CLASSES``).

    **Reward** (dense shaping): ``-(d_t - d_{t-1}) - 0.5 (e_t - e_{t-1}) - 0.01`` where d is the centre distance to
    the slot (m) and e the heading error (rad), plus +10 on success, -10 on collision and -5 for leaving the map.

    **Termination**: success (stopped for ``hold_time`` inside the tolerances), collision (any contact of the ego's
    footprint with a parked car, pedestrian, wall, kerb or planter), leaving the map. **Truncation**: timeout after
    ``timeout_s`` (30 s).

    **Info**: ``is_success``, ``is_collision``, ``is_timeout``, ``position_error`` (m), ``orientation_error`` (deg),
    ``longitudinal_error``, ``lateral_error``, ``termination`` (``success | collision | timeout | out_of_map`` or
    None), ``collided_with``, ``elapsed_time`` (s), ``target_slot``, ``scenario``.

    ``reset(options=...)`` accepts ``target_slot`` (int) and ``start_pose`` ((x, y, yaw) of the ego centre).
    Without ``start_pose`` the start is drawn ``start_distance`` metres from the slot centre, on the side
    ``start_side`` (``any``, ``ahead``: the car drives towards the slot, ``behind``: it has driven past it).
    ``pedestrian_traffic`` (``pedestrians.PedestrianTraffic`` or its fields as a dict) sets how many pedestrians an
    episode draws and when they set off; its default is the world's, a busier one is a training-time option.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scenario: str = "perpendicular",
        render_mode: str | None = "rgb_array",
        image_size: int | tuple[int, int] = 128,
        use_cameras: bool = True,
        depth: bool = False,
        bev: bool = False,
        bev_range: float = 10.0,
        bev_resolution: float = 0.1,
        max_pedestrians: int = MAX_PEDESTRIANS,
        pedestrian_history: int = PED_HISTORY,
        slot_split: str = "all",
        occupancy: tuple[float, float] = (0.3, 0.9),
        start_distance: tuple[float, float] = START_DISTANCE,
        start_side: str = "any",
        timeout_s: float = 30.0,
        tolerance: SuccessTolerance | dict | None = None,
        physics_hz: int = 30,
        control_hz: int = 10,
        render_size: int = 512,
        render_cameras_in_view: bool = False,
        layout_kwargs: dict | None = None,
        pedestrian_traffic: PedestrianTraffic | dict | None = None,
    ) -> None:
        super().__init__()
        h, w = (image_size, image_size) if isinstance(image_size, int) else tuple(image_size)
        if h <= 0 or w <= 0:
            raise ValueError(f"image_size must be positive, got {image_size}.")
        if max_pedestrians < 0:
            raise ValueError(f"max_pedestrians must be >= 0, got {max_pedestrians}.")
        if pedestrian_history < 3:
            raise ValueError(
                f"pedestrian_history must be >= 3 (for accelerations), got {pedestrian_history}."
            )
        if isinstance(pedestrian_traffic, dict):
            pedestrian_traffic = PedestrianTraffic(**pedestrian_traffic)
        self.pedestrian_traffic = pedestrian_traffic or PedestrianTraffic()
        self.pedestrian_traffic.check(max_pedestrians)
        if physics_hz % control_hz != 0:
            raise ValueError(f"physics_hz ({physics_hz}) must be a multiple of control_hz ({control_hz}).")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"Unsupported render_mode {render_mode!r}; only 'rgb_array'.")
        self.layout = LayoutOptions(
            scenario=scenario, slot_split=slot_split, occupancy=tuple(occupancy), **(layout_kwargs or {})
        )
        self.scenario = scenario
        self.render_mode = render_mode
        self.image_size = (h, w)
        self.use_cameras = use_cameras
        self.use_depth = depth
        self.use_bev = bev
        self.bev_spec = BevSpec(-bev_range, bev_range, -bev_range, bev_range, bev_resolution)
        self.max_pedestrians = max_pedestrians
        self.pedestrian_history = pedestrian_history
        self.start_distance = check_start_options(start_distance, start_side)
        self.start_side = start_side
        self.timeout_s = timeout_s
        if isinstance(tolerance, dict):
            tolerance = SuccessTolerance(**tolerance)
        self.tolerance = tolerance or SuccessTolerance()
        self.physics_dt = 1.0 / physics_hz
        self.substeps = physics_hz // control_hz
        self.control_dt = 1.0 / control_hz
        self.render_size = render_size
        self.render_cameras_in_view = render_cameras_in_view
        self.params = VehicleParams()
        self.metadata = {**self.metadata, "render_fps": control_hz}
        self.task = scenario
        self.task_description = TASK_DESCRIPTIONS[scenario]
        self.either_heading = scenario == "perpendicular"

        self.action_space = spaces.Box(
            low=np.array([-1.0, -1.0, 0.0], dtype=np.float32),
            high=np.array([1.0, 1.0, 1.0], dtype=np.float32),
            dtype=np.float32,
        )
        obs: dict[str, spaces.Space] = {}
        if use_cameras:
            obs["pixels"] = spaces.Dict(
                {name: spaces.Box(0, 255, (h, w, 3), dtype=np.uint8) for name in CAMERA_NAMES}
            )
        obs["agent_pos"] = spaces.Box(-np.inf, np.inf, (4,), dtype=np.float32)
        obs["goal"] = spaces.Box(-np.inf, np.inf, (3,), dtype=np.float32)
        obs["pedestrians"] = spaces.Box(
            -np.inf, np.inf, (max_pedestrians, pedestrian_history, PED_FEATURES), dtype=np.float32
        )
        if depth:
            obs["depth"] = spaces.Box(0.0, np.inf, (len(CAMERA_NAMES), h, w), dtype=np.float32)
        if bev:
            obs["bev"] = spaces.Box(0, 1, (len(BEV_CLASSES), *self.bev_spec.shape), dtype=np.uint8)
        self.observation_space = spaces.Dict(obs)

        self.scene: Scene | None = None
        self.renderer = None
        self.world: CollisionWorld | None = None
        self.ego = VehicleState()
        self.tracker = PedestrianTracker(max_pedestrians, pedestrian_history, self.control_dt)

    # ------------------------------------------------------------------ geometry helpers
    def camera_intrinsics(self) -> np.ndarray:
        """(4, 3, 3) pinhole matrices of the cameras at this env's image size, in ``CAMERA_NAMES`` order."""
        from .rig import rig_intrinsics

        return rig_intrinsics(self.image_size[1], self.image_size[0])

    def camera_extrinsics(self) -> np.ndarray:
        """(4, 4, 4) camera -> ego transforms, in ``CAMERA_NAMES`` order."""
        from .rig import rig_extrinsics

        return rig_extrinsics()

    def errors(self) -> tuple[float, float, float, float]:
        """(longitudinal, lateral, position, orientation-deg) errors of the ego against the target slot."""
        t = self.scene.target
        return slot_errors(self.ego.x, self.ego.y, self.ego.yaw, t.x, t.y, t.yaw, self.either_heading)

    def _within_tolerance(self, lon: float, lat: float, oe: float) -> bool:
        tol = self.tolerance
        return abs(lon) <= tol.longitudinal and abs(lat) <= tol.lateral and oe <= tol.yaw_deg

    def _potential(self) -> float:
        _, _, pe, oe = self.errors()
        return -(pe + 0.5 * math.radians(oe))

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = options or {}
        rng = self.np_random
        self.scene = make_scene(self.layout, rng, options.get("target_slot"))
        if "start_pose" in options:
            x, y, yaw = (float(v) for v in options["start_pose"])
        else:
            x, y, yaw = sample_start(self.scene, rng, self.params, self.start_distance, self.start_side)
        self.ego = VehicleState(x=x, y=y, yaw=yaw)
        self.pedestrians = spawn_pedestrians(
            self.scene, rng, self.max_pedestrians, (x, y), traffic=self.pedestrian_traffic
        )
        self.world = CollisionWorld(self.scene, self.params, self.max_pedestrians)
        self.world.set_ego(x, y, yaw)
        self.world.set_pedestrians([None] * self.max_pedestrians)
        if self.use_cameras or self.use_bev or self.render_mode is not None:
            from .render import SceneRenderer

            self.renderer = SceneRenderer(
                self.scene,
                image_size=self.image_size,
                rig=DEFAULT_RIG,
                bev=self.bev_spec,
                ego_params=self.params,
            )
        self.time = 0.0
        self.stopped_in_slot = 0.0
        self.collided_with: list[str] = []
        self.tracker.reset()
        self._update_pedestrians(0.0)
        self.tracker.push(self.pedestrians)
        self._last_potential = self._potential()
        self._last_action = np.zeros(3, dtype=np.float32)
        return self._observation(), self._info(None)

    def _validated_action(self, action: Any) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (3,):
            raise ValueError(
                f"Action must have shape (3,) = [throttle_brake, steer, reverse], got shape {a.shape}."
            )
        if not np.all(np.isfinite(a)):
            raise ValueError(f"Action contains NaN or inf: {a.tolist()}.")
        return np.clip(a, self.action_space.low, self.action_space.high)

    def _ped_positions(self) -> list[np.ndarray | None]:
        out: list[np.ndarray | None] = [None] * self.max_pedestrians
        for k, p in enumerate(self.pedestrians):
            if p.active:
                out[k] = p.position
        return out

    def _update_pedestrians(self, dt: float) -> None:
        ego_stopped = abs(self.ego.speed) < self.params.standstill_speed
        gap = self.world.pedestrian_gap
        for p in self.pedestrians:
            step_pedestrian(p, self.time, dt, gap, ego_stopped)
        self.world.set_pedestrians(self._ped_positions())

    def step(self, action: Any):
        if self.scene is None:
            raise RuntimeError("Call reset() before step().")
        a = self._validated_action(action)
        self._last_action = a.astype(np.float32)
        gear_cmd = REVERSE if a[2] > 0.5 else FORWARD
        collided = False
        for _ in range(self.substeps):
            self.ego = step_vehicle(
                self.ego, float(a[0]), float(a[1]), gear_cmd, self.physics_dt, self.params
            )
            self.world.set_ego(self.ego.x, self.ego.y, self.ego.yaw)
            self.time += self.physics_dt
            self._update_pedestrians(self.physics_dt)
            contacts = self.world.ego_contacts()
            if contacts:
                self.collided_with = contacts
                collided = True
                break
        self.tracker.push(self.pedestrians)

        lon, lat, pe, oe = self.errors()
        inside = self._within_tolerance(lon, lat, oe)
        if inside and abs(self.ego.speed) < self.tolerance.stop_speed:
            self.stopped_in_slot += self.control_dt
        else:
            self.stopped_in_slot = 0.0
        x0, y0, x1, y1 = self.scene.bounds
        out_of_map = not (x0 <= self.ego.x <= x1 and y0 <= self.ego.y <= y1)
        success = (not collided) and self.stopped_in_slot + 1e-9 >= self.tolerance.hold_time
        timeout = self.time + 1e-9 >= self.timeout_s

        potential = self._potential()
        reward = potential - self._last_potential - 0.01
        self._last_potential = potential
        termination = None
        if collided:
            termination, reward = "collision", reward - 10.0
        elif out_of_map:
            termination, reward = "out_of_map", reward - 5.0
        elif success:
            termination, reward = "success", reward + 10.0
        elif timeout:
            termination = "timeout"
        terminated = termination in ("collision", "out_of_map", "success")
        truncated = termination == "timeout"
        return self._observation(), float(reward), terminated, truncated, self._info(termination)

    def _observation(self) -> dict[str, Any]:
        e = self.ego
        t = self.scene.target
        c, s = math.cos(e.yaw), math.sin(e.yaw)
        dx, dy = t.x - e.x, t.y - e.y
        goal = np.array([c * dx + s * dy, -s * dx + c * dy, wrap_angle(t.yaw - e.yaw)], dtype=np.float32)
        obs: dict[str, Any] = {}
        peds_xy = np.array([p.position for p in self.pedestrians if p.active], dtype=np.float64).reshape(
            -1, 2
        )
        pose = (e.x, e.y, e.yaw)
        if self.use_cameras:
            pixels, depth = self.renderer.render_cameras(pose, peds_xy, depth=self.use_depth)
            obs["pixels"] = pixels
        obs["agent_pos"] = np.array([e.speed, e.accel, e.steer, float(e.gear)], dtype=np.float32)
        obs["goal"] = goal
        obs["pedestrians"] = self.tracker.observation(e.x, e.y, e.yaw)
        if self.use_depth:
            obs["depth"] = np.stack([depth[name] for name in CAMERA_NAMES]).astype(np.float32)
        if self.use_bev:
            obs["bev"] = self.renderer.render_bev(pose, peds_xy)
        return obs

    def _info(self, termination: str | None) -> dict[str, Any]:
        lon, lat, pe, oe = self.errors()
        return {
            "is_success": termination == "success",
            "is_collision": termination == "collision",
            "is_timeout": termination == "timeout",
            "position_error": pe,
            "orientation_error": oe,
            "longitudinal_error": lon,
            "lateral_error": lat,
            "termination": termination,
            "collided_with": list(self.collided_with),
            "elapsed_time": self.time,
            "target_slot": self.scene.target.index,
            "scenario": self.scenario,
        }

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            return None
        e = self.ego
        peds_xy = np.array([p.position for p in self.pedestrians if p.active], dtype=np.float64).reshape(
            -1, 2
        )
        lon, lat, pe, oe = self.errors()
        text = [
            f"{self.scenario}  t={self.time:4.1f}s  v={e.speed:+.2f} m/s  gear={'R' if e.gear else 'D'}",
            f"PE={pe:.2f} m  OE={oe:.1f} deg  a=[{self._last_action[0]:+.2f} {self._last_action[1]:+.2f} "
            f"{self._last_action[2]:.0f}]",
        ]
        top = self.renderer.render_top_view((e.x, e.y, e.yaw), e.steer, peds_xy, self.render_size, text)
        if not self.render_cameras_in_view:
            return top
        pixels, _ = self.renderer.render_cameras((e.x, e.y, e.yaw), peds_xy, depth=False)
        import cv2

        tile = self.render_size // 2
        cams = [cv2.resize(pixels[n], (tile, tile), interpolation=cv2.INTER_NEAREST) for n in CAMERA_NAMES]
        grid = np.concatenate([np.concatenate(cams[:2], axis=1), np.concatenate(cams[2:], axis=1)], axis=0)
        return np.concatenate([top, grid], axis=1)

    # Handy for the expert and the benchmark.
    def target_slots(self) -> list[int]:
        """Target slots of this env's split."""
        return split_slots(self.layout.num_slots, self.layout.slot_split)
