"""Ego-vehicle kinematics: a kinematic bicycle model with CARLA-style controls.

Everything here is a pure function of its inputs so it is easy to test and to reuse in the expert's planner.

Conventions (used across the package): world frame x east, y north, z up, yaw counter-clockwise from +x, metres,
radians, seconds. The vehicle's reference point is the centre of its body footprint; the bicycle model is integrated
about the rear axle, which sits ``params.rear_axle_offset`` behind the centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FORWARD = 0
REVERSE = 1


@dataclass(frozen=True)
class VehicleParams:
    """Geometry and limits of the ego car (a mid-size sedan)."""

    length: float = 4.7
    """Body length, m."""
    width: float = 1.85
    """Body width, m."""
    height: float = 1.5
    """Body height, m (used by the renderer)."""
    wheelbase: float = 2.9
    """Distance between the axles, m. The axles are centred in the body (0.9 m overhangs)."""
    max_steer: float = math.radians(35.0)
    """Largest road-wheel angle, rad. With the wheelbase this gives a turning circle of about 12 m."""
    max_steer_rate: float = math.radians(90.0)
    """Road-wheel steering rate limit, rad/s."""
    max_speed_forward: float = 3.0
    """Speed cap in forward gear, m/s."""
    max_speed_reverse: float = 2.0
    """Speed cap in reverse gear, m/s."""
    max_accel: float = 2.5
    """Acceleration at full throttle, m/s^2."""
    max_brake: float = 5.0
    """Deceleration at full brake, m/s^2."""
    coast_decel: float = 0.3
    """Rolling resistance when neither throttle nor brake is applied, m/s^2."""
    standstill_speed: float = 0.05
    """Below this |v| (m/s) the car counts as stopped: gear changes take effect and it comes to rest."""

    @property
    def rear_axle_offset(self) -> float:
        """Distance from the body centre back to the rear axle, m."""
        return self.wheelbase / 2.0

    @property
    def min_turning_radius(self) -> float:
        """Radius of the rear-axle circle at full lock, m."""
        return self.wheelbase / math.tan(self.max_steer)


@dataclass
class VehicleState:
    """Dynamic state of the ego car. ``x, y, yaw`` are the body-centre pose in the world frame."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    speed: float = 0.0
    """Signed speed along the heading, m/s (negative when reversing)."""
    accel: float = 0.0
    """Signed longitudinal acceleration of the last step, m/s^2."""
    steer: float = 0.0
    """Road-wheel angle, rad (positive turns left)."""
    gear: int = FORWARD
    """``FORWARD`` (0) or ``REVERSE`` (1)."""

    def copy(self) -> VehicleState:
        return VehicleState(self.x, self.y, self.yaw, self.speed, self.accel, self.steer, self.gear)

    @property
    def pose(self) -> np.ndarray:
        return np.array([self.x, self.y, self.yaw], dtype=np.float64)


def wrap_angle(a: float | np.ndarray) -> float | np.ndarray:
    """Wrap an angle (or array of angles) to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def longitudinal_accel(speed: float, gear: int, throttle_brake: float, params: VehicleParams) -> float:
    """Commanded acceleration (signed, along the heading) for one signed throttle/brake input.

    ``throttle_brake`` > 0 pushes the car in the direction of its gear; < 0 brakes towards standstill; 0 coasts.
    Brake and coasting never reverse the direction of motion (that is handled by clamping in ``step_vehicle``).
    """
    direction = 1.0 if gear == FORWARD else -1.0
    if throttle_brake > 0.0:
        a = direction * throttle_brake * params.max_accel
        # Moving against the gear (e.g. rolling forward in reverse gear): the drive torque still applies.
        return a
    decel = -throttle_brake * params.max_brake if throttle_brake < 0.0 else params.coast_decel
    if abs(speed) < 1e-9:
        return 0.0
    return -math.copysign(decel, speed)


def gear_change_pending(
    requested_reverse: bool | np.ndarray,
    gear: int | np.ndarray,
    speed: float | np.ndarray,
    params: VehicleParams,
) -> bool | np.ndarray:
    """Whether a requested gear (reverse flag) differs from the engaged ``gear`` while the car still moves, so that
    :func:`step_vehicle` cannot engage it yet and a throttle acts in the engaged gear. Scalars or arrays."""
    other = np.asarray(requested_reverse, dtype=float) > 0.5
    engaged = np.asarray(gear, dtype=float) > 0.5
    pending = (other != engaged) & (np.abs(np.asarray(speed, dtype=float)) >= params.standstill_speed)
    return bool(pending) if pending.ndim == 0 else pending


def step_vehicle(
    state: VehicleState,
    throttle_brake: float,
    steer_cmd: float,
    gear_cmd: int,
    dt: float,
    params: VehicleParams,
) -> VehicleState:
    """Advance the vehicle by ``dt`` seconds. Inputs must already be clipped to their ranges.

    Args:
        state: current state (not modified).
        throttle_brake: signed pedal in [-1, 1].
        steer_cmd: steering command in [-1, 1]; the road wheel moves towards ``steer_cmd * max_steer`` at
            most ``max_steer_rate`` per second.
        gear_cmd: requested gear; it only engages while the car is at a standstill, as in a real car.
        dt: time step, s.
        params: vehicle parameters.

    Returns:
        The new state.
    """
    s = state.copy()
    if gear_cmd != s.gear and abs(s.speed) < params.standstill_speed:
        s.gear = gear_cmd
        s.speed = 0.0

    target_steer = steer_cmd * params.max_steer
    max_delta = params.max_steer_rate * dt
    s.steer = s.steer + float(np.clip(target_steer - s.steer, -max_delta, max_delta))

    a = longitudinal_accel(s.speed, s.gear, throttle_brake, params)
    v_new = s.speed + a * dt
    # Brakes and rolling resistance stop the car; they never push it backwards.
    if throttle_brake <= 0.0 and s.speed != 0.0 and np.sign(v_new) != np.sign(s.speed):
        v_new = 0.0
    v_new = float(np.clip(v_new, -params.max_speed_reverse, params.max_speed_forward))
    if throttle_brake <= 0.0 and abs(v_new) < params.standstill_speed * 0.5:
        v_new = 0.0
    s.accel = (v_new - s.speed) / dt

    # Integrate the rear-axle bicycle model with the mean speed over the step (exact for a constant steer arc).
    v_mean = 0.5 * (s.speed + v_new)
    rx = s.x - params.rear_axle_offset * math.cos(s.yaw)
    ry = s.y - params.rear_axle_offset * math.sin(s.yaw)
    dist = v_mean * dt
    curvature = math.tan(s.steer) / params.wheelbase
    dyaw = dist * curvature
    if abs(dyaw) < 1e-9:
        rx += dist * math.cos(s.yaw)
        ry += dist * math.sin(s.yaw)
    else:
        r = 1.0 / curvature
        rx += r * (math.sin(s.yaw + dyaw) - math.sin(s.yaw))
        ry += r * (-math.cos(s.yaw + dyaw) + math.cos(s.yaw))
    yaw = float(wrap_angle(s.yaw + dyaw))
    s.x = rx + params.rear_axle_offset * math.cos(yaw)
    s.y = ry + params.rear_axle_offset * math.sin(yaw)
    s.yaw = yaw
    s.speed = v_new
    return s


def footprint(x: float, y: float, yaw: float, length: float, width: float) -> np.ndarray:
    """Corners (4, 2) of an oriented rectangle centred at (x, y), counter-clockwise from rear-right."""
    c, s = math.cos(yaw), math.sin(yaw)
    hl, hw = length / 2.0, width / 2.0
    local = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.array([x, y])
