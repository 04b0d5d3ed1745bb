"""Path tracking and pedestrian yielding for the expert.

``PathTracker`` follows a planned rear-axle path gear segment by gear segment:
- steering: curvature feed-forward from the path (looked up slightly ahead, because the wheel turns at a limited
  rate) plus a linear feedback on the lateral and heading errors of the rear axle, written in travelled distance
  so the same gains work forward and in reverse (``kappa = kappa_path - b e - a d e_theta``, d = +/-1 the gear;
  this makes e'' + a e' + b e = 0 along the path, critically damped for a = 2 / L, b = 1 / L^2);
- speed: a profile that brakes to a stop at every cusp and at the goal, slows down where the path's curvature
  jumps (so the rate-limited wheel keeps up), and a proportional accelerator/brake law on top;
- at every segment start the car stands still, engages the gear and turns the wheel to the segment's first
  curvature before it moves, so each gear segment starts exactly on its arc.

``PedestrianGuard`` predicts each observed pedestrian ahead at constant velocity (its current velocity and, for a
pedestrian that has just stopped, the velocity it last walked at) and tells the tracker to brake when one would come
near the car's swept path over the next few metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..pedestrians import PEDESTRIAN_RADIUS
from ..vehicle import VehicleParams, wrap_angle
from .geometry import SampledPath, box_sdf


@dataclass(frozen=True)
class TrackerConfig:
    """Gains and limits of the tracker (SI units)."""

    speed_forward: float = 3.0
    """Cruise speed in forward gear, m/s (the car's cap)."""
    speed_reverse: float = 2.0
    """Cruise speed in reverse, m/s (the car's cap)."""
    decel: float = 2.2
    """Planned deceleration towards stops, m/s^2 (the car can do 5)."""
    creep_speed: float = 0.3
    """Slowest speed of the profile before a stop, m/s."""
    stop_tolerance: float = 0.02
    """A segment is done when less than this distance remains, m."""
    speed_gain: float = 2.5
    """Accelerator/brake: commanded acceleration per m/s of speed error, 1/s."""
    convergence_length: float = 1.6
    """L of the lateral feedback, m: errors decay over about this distance of travel."""
    damping: float = 1.0
    final_heading_distance: float = 1.2
    """Over the last metres of a final straight, steer on the heading error alone, m ..."""
    final_heading_length: float = 0.6
    """... making it decay over about this distance, m."""
    steer_lookahead_time: float = 0.2
    """Curvature feed-forward is read this far ahead (times the speed), s: the wheel lags the command."""
    transition_distance: float = 0.5
    """Where the path's curvature jumps, slow down so the wheel turns within about this distance, m."""
    align_tolerance: float = math.radians(1.5)
    """At a segment start, turn the wheel to within this of its target before moving, rad."""
    max_align_time: float = 0.6
    """... but inside the success box wait at most this long (a 1 s standstill there ends the episode), s."""
    rolling_start: bool = True
    """Start moving as soon as the gear is engaged and creep (``creep_speed``) until the wheel reaches its target,
    instead of waiting at a standstill for the wheel. A policy imitating the expert cannot see the plan, so it
    cannot tell when a standstill pre-steer would end; braking frames at a standstill then teach it to stay put."""
    rolling_start_min_length: float = 0.0
    """... only on gear segments at least this long, m (0: every segment; a larger value makes shorter segments
    turn the wheel at a standstill first)."""
    shift_and_go: bool = True
    """At a gear change, request the next segment's gear and pull away on the same control step the car comes to
    rest (the car engages a requested gear at a standstill before it applies the pedal), instead of braking at a
    standstill for one step in the old gear and one more while the new gear engages. Those two standing brake
    frames look like a wait to a policy that imitates the expert (it cannot see the plan), and a policy that copies
    the first of them (brake, old gear) never reaches the second: it stands still until the timeout
    (``bench/stall_probe.py``). False: the behaviour the datasets of sessions 1-10 were recorded with."""
    deviation_limit: float = 0.35
    """Lateral error that aborts the segment for a re-plan, m."""
    heading_deviation_limit: float = math.radians(12.0)


def gear_segments(path: SampledPath) -> list[tuple[int, int]]:
    """(first, last) sample indices of each constant-gear stretch; neighbours share the cusp sample."""
    d = path.direction
    cuts = [0] + [i for i in range(1, len(d) - 1) if d[i] != d[i - 1]] + [len(d) - 1]
    return [(cuts[k], cuts[k + 1]) for k in range(len(cuts) - 1) if cuts[k + 1] > cuts[k]] or [
        (0, len(d) - 1)
    ]


def speed_profile(
    s: np.ndarray, curvature: np.ndarray, v_max: float, params: VehicleParams, cfg: TrackerConfig
) -> np.ndarray:
    """Reference speed (>= 0) at each sample of one gear segment; 0 at its end.

    The wheel needs ``dk_steer / max_steer_rate`` seconds to follow a curvature jump; capping the speed near the
    jump keeps the distance covered meanwhile below ``transition_distance``. The backward pass makes every cap
    reachable with ``decel``.
    """
    n = len(s)
    cap = np.full(n, v_max)
    steer = np.arctan(params.wheelbase * curvature)
    jumps = np.nonzero(np.abs(np.diff(steer)) > 1e-3)[0]
    for j in jumps:
        dt = abs(steer[j + 1] - steer[j]) / params.max_steer_rate
        v_j = max(cfg.creep_speed, cfg.transition_distance / dt)
        near = np.abs(s - s[j + 1]) < cfg.transition_distance + 0.2
        cap[near] = np.minimum(cap[near], v_j)
    v = cap.copy()
    v[-1] = 0.0
    ds = np.diff(s)
    for i in range(n - 2, -1, -1):
        v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2.0 * cfg.decel * ds[i]))
    # Creep until the very end: a profile that reaches 0 early would stall the car short of its stop.
    rem = s[-1] - s
    v = np.where(rem > cfg.stop_tolerance, np.maximum(v, np.minimum(cfg.creep_speed, cap)), 0.0)
    return v


def pedal_for(accel: float, params: VehicleParams) -> float:
    """Signed pedal (throttle > 0, brake < 0) that produces ``accel`` along the motion (>0 speeds up)."""
    if accel >= 0.0:
        return float(min(1.0, accel / params.max_accel))
    return float(max(-1.0, accel / params.max_brake))


def speed_limit_pedal(speed: float, limit: float, params: VehicleParams, cfg: TrackerConfig) -> float:
    """The tracker's speed law towards ``limit`` (m/s) for a car at signed ``speed``: the pedal of
    ``cfg.speed_gain * (limit - |speed|)`` (a throttle below the limit, a brake above it)."""
    return pedal_for(cfg.speed_gain * (limit - abs(speed)), params)


@dataclass
class TrackerOutput:
    """One control decision of the tracker."""

    pedal: float
    steer: float
    reverse: bool
    done: bool
    """The whole path is driven and the car is stopped at its end."""
    replan: bool
    """The car strayed from the path: stop and plan again."""
    reason: str = "track"
    """Why this control, one of :data:`TRACKER_REASONS` (a probe of the labels; the controls do not depend on it)."""


TRACKER_REASONS = ("track", "start", "stop", "deviation", "finished")
"""``TrackerOutput.reason``: following the speed profile; waiting at a segment start (gear, wheel); braking to
the stop at a segment end; off the deviation limits (brake, re-plan); the path is driven."""


class PathTracker:
    """Stateful follower of one ``SampledPath`` (rear-axle poses).

    ``flying_start``: the path was planned from where a moving car is (a re-plan while moving): its first segment
    starts without a stop when the car already rolls in that segment's direction in its gear (turning the wheel
    on the move at creep speed if needed). Otherwise every segment starts from a standstill.
    """

    def __init__(
        self,
        path: SampledPath,
        params: VehicleParams,
        config: TrackerConfig | None = None,
        flying_start: bool = False,
    ) -> None:
        self.path = path
        self.flying_start = flying_start
        self.params = params
        self.cfg = config or TrackerConfig()
        self.segments = gear_segments(path)
        self.seg = 0
        self.idx = 0
        self.moving = False
        """True once the current segment's start alignment is done."""
        self.align_time = 0.0
        self.aligning = False
        """Rolling start: moving, but the wheel has not reached the segment's first curvature yet."""
        self.profiles = []
        for a, b in self.segments:
            d = int(path.direction[a])
            vmax = self.cfg.speed_forward if d > 0 else self.cfg.speed_reverse
            self.profiles.append(
                speed_profile(path.s[a : b + 1], path.curvature[a : b + 1], vmax, params, self.cfg)
            )
        self.finished = False
        self.standstill_time = 0.0
        # Reference speed along the whole path (for the pedestrian forecast).
        self.v_ref = np.zeros(len(path.s))
        for (a, b), prof in zip(self.segments, self.profiles, strict=True):
            self.v_ref[a : b + 1] = np.maximum(self.v_ref[a : b + 1], prof)

    # ------------------------------------------------------------------ queries
    def lookahead_indices(self, distance: float) -> np.ndarray:
        """Sample indices from the current one to ``distance`` metres ahead along the path (across cusps)."""
        s = self.path.s
        end = int(np.searchsorted(s, s[self.idx] + distance, side="right"))
        return np.arange(self.idx, max(self.idx + 1, min(end, len(s))))

    def forecast(
        self, speed: float, distance: float, stride: int = 5, accel: float = 1.5, dwell: float = 0.8
    ) -> tuple[np.ndarray, np.ndarray]:
        """Sample indices over the next ``distance`` metres (every ``stride``-th) and the times the car reaches
        them if it drives on now: the speed profile, reached with ``accel`` from the current ``speed``, plus a
        ``dwell`` standstill at each cusp (gear change and steering)."""
        idx = self.lookahead_indices(distance)[::stride]
        s, d = self.path.s[idx], self.path.direction[idx]
        times = np.zeros(len(idx))
        t, v = 0.0, abs(speed)
        for j in range(1, len(idx)):
            if d[j] != d[j - 1]:
                t += dwell
                v = 0.0
            ds = float(s[j] - s[j - 1])
            v_next = min(max(float(self.v_ref[idx[j]]), 0.3), math.sqrt(v * v + 2.0 * accel * ds))
            t += ds / max(0.5 * (v + v_next), 0.2)
            v = v_next
            times[j] = t
        return idx, times

    def _nearest(self, x: float, y: float) -> int:
        """Index of the nearest sample of the current segment, searched near the last one (paths cross
        themselves at cusps, so a global search could jump segments)."""
        a, b = self.segments[self.seg]
        lo = max(a, self.idx - 10)
        hi = min(b, self.idx + 60)
        px, py = self.path.x[lo : hi + 1], self.path.y[lo : hi + 1]
        k = int(np.argmin((px - x) ** 2 + (py - y) ** 2))
        return lo + k

    # ------------------------------------------------------------------ control
    def step(
        self, rear: tuple[float, float, float], speed: float, steer: float, gear: int, hurry: bool = False
    ) -> TrackerOutput:
        """Controls for the current rear-axle pose, signed speed, road-wheel angle (rad) and gear (0/1).

        ``hurry``: the car is already inside the env's success box, where standing still for the env's hold time
        ends the episode; then a segment start waits at most ``max_align_time`` for the wheel.
        """
        p, cfg, path = self.params, self.cfg, self.path
        if self.finished:
            return TrackerOutput(-1.0, steer / p.max_steer, gear == 1, True, False, "finished")
        a, b = self.segments[self.seg]
        d = int(path.direction[a])
        want_reverse = d < 0
        x, y, yaw = rear
        self.idx = self._nearest(x, y)
        i = self.idx
        # Errors of the rear axle against the path point (path heading = car heading along the path).
        px, py, pyaw = path.x[i], path.y[i], path.yaw[i]
        # Interpolate between samples (the path heading moves 0.6 deg per 5 cm sample on a full-lock arc).
        along = (x - px) * math.cos(pyaw) + (y - py) * math.sin(pyaw)
        k_here = float(path.curvature[i if d * along >= 0 or i == a else i - 1])
        pyaw = pyaw + k_here * along
        e = -(x - px) * math.sin(pyaw) + (y - py) * math.cos(pyaw)
        e_th = float(wrap_angle(yaw - pyaw))
        standing = abs(speed) < p.standstill_speed
        if abs(e) > cfg.deviation_limit or abs(e_th) > cfg.heading_deviation_limit:
            return TrackerOutput(-1.0, steer / p.max_steer, gear == 1, False, True, "deviation")

        # Steering: feed-forward curvature a little ahead (the wheel lags), plus feedback on the errors.
        s = path.s
        look = s[i] + max(abs(speed), 0.05) * cfg.steer_lookahead_time
        j = min(b - 1, max(i, int(np.searchsorted(s, look, side="left")))) if b > a else a
        rem = float(s[b] - s[i]) - d * along  # remaining distance in this segment
        L = cfg.convergence_length
        last = self.seg == len(self.segments) - 1
        if last and rem < cfg.final_heading_distance and abs(path.curvature[b - 1]) < 1e-9:
            # Last metres of the final straight: the heading tolerance (0.5 deg) is far tighter than the
            # position one (0.5 m), so correct heading only, faster.
            k_cmd = -d * e_th / cfg.final_heading_length
        else:
            k_cmd = float(path.curvature[j]) - e / L**2 - 2.0 * cfg.damping / L * d * e_th
        k_max = math.tan(p.max_steer) / p.wheelbase
        k_cmd = float(np.clip(k_cmd, -k_max, k_max))
        steer_cmd = math.atan(p.wheelbase * k_cmd) / p.max_steer

        self.standstill_time = self.standstill_time + 0.1 if standing else 0.0
        if not self.moving:
            # Segment start: engage the gear and pre-steer at a standstill, so the car starts on its arc.
            target = math.atan(p.wheelbase * float(path.curvature[a]))
            rolling = cfg.rolling_start and float(path.s[b] - path.s[a]) >= cfg.rolling_start_min_length
            aligned = abs(steer - target) < cfg.align_tolerance or (
                hurry and self.standstill_time >= cfg.max_align_time
            )
            # With shift_and_go the gear this step requests engages before the pedal acts (the car is standing).
            in_gear = (gear == 1) == want_reverse or cfg.shift_and_go
            # A flying start needs the engaged gear itself: the car cannot shift while it moves.
            flying = (
                self.flying_start
                and self.seg == 0
                and not standing
                and (gear == 1) == want_reverse
                and speed * d > 0
            )
            if (standing and in_gear and (aligned or rolling)) or flying:
                self.moving = True
                self.aligning = not aligned
                self.align_time = 0.0
            else:
                return TrackerOutput(-1.0, target / p.max_steer, want_reverse, False, False, "start")

        if rem <= cfg.stop_tolerance:
            # End of the gear segment: brake to a stop, then move on to the next one.
            if standing:
                if self.seg + 1 < len(self.segments):
                    self.seg += 1
                    self.idx = self.segments[self.seg][0]
                    self.moving = False
                    if cfg.shift_and_go:
                        # Start the next segment on this very step (its gear, its pull-away); the step is
                        # counted once in the standstill time.
                        self.standstill_time -= 0.1
                        return self.step(rear, speed, steer, gear, hurry)
                    nk = float(path.curvature[self.idx])
                    return TrackerOutput(
                        -1.0, math.atan(p.wheelbase * nk) / p.max_steer, want_reverse, False, False, "stop"
                    )
                self.finished = True
                return TrackerOutput(-1.0, steer / p.max_steer, want_reverse, True, False, "finished")
            return TrackerOutput(-1.0, steer_cmd, want_reverse, False, False, "stop")

        v_now = speed * d  # speed in the wanted direction
        v_ref = float(self.profiles[self.seg][i - a])
        v_ref = max(v_ref, cfg.creep_speed)  # creep to the stop; the stop itself is the braking law below
        if self.aligning:
            # Rolling start: creep while the wheel is still turning towards the segment's first curvature.
            # It ends once the wheel is where the tracker wants it (or after max_align_time of creeping).
            self.align_time += 0.1
            self.aligning = (
                abs(steer - steer_cmd * p.max_steer) >= 2.0 * cfg.align_tolerance
                and self.align_time < cfg.max_align_time
            )
            if self.aligning:
                v_ref = min(v_ref, cfg.creep_speed)
        accel = cfg.speed_gain * (v_ref - v_now)
        if v_now > 0.0:
            # The deceleration that stops the car exactly at the segment end; take over once the profile's
            # gentler braking would no longer make it.
            need = v_now * v_now / (2.0 * max(rem - 0.5 * cfg.stop_tolerance, 1e-3))
            if need > 0.8 * cfg.decel:
                accel = min(accel, -need)
        return TrackerOutput(pedal_for(accel, p), steer_cmd, want_reverse, False, False)


# ---------------------------------------------------------------------- pedestrians
@dataclass(frozen=True)
class YieldConfig:
    """Pedestrian yielding: when to stop for a pedestrian and when to go again."""

    horizon: float = 4.0
    """Prediction horizon, s."""
    dt: float = 0.25
    """Prediction step, s."""
    lookahead: float = 6.0
    """Length of the path ahead that is checked, m (across cusps)."""
    early: float = 0.4
    """The car may reach a pose this much before its forecast, s."""
    late: float = 1.0
    """... or still be there this much after it, s."""
    margin: float = 0.4
    """Clearance kept between a predicted pedestrian disc and the car's outline, m."""
    moving_speed: float = 0.2
    """A pedestrian slower than this counts as standing; its last faster velocity is also predicted, m/s."""
    clear_steps: int = 2
    """Go again only after this many clear control steps in a row."""
    path: str = "plan"
    """Whose swept path is checked, one of :data:`YIELD_PATHS`: ``plan``, the planned path over the lookahead with
    the tracker's forecast times; ``arc``, the car's own arc at the current road-wheel angle in the gear the control
    asks for, over the same lookahead with :func:`creep_times` (a path that a policy sees: its state and its own
    gear, no plan); ``plan_or_arc``, hold if either says so."""

    def __post_init__(self) -> None:
        if self.path not in YIELD_PATHS:
            raise ValueError(f"YieldConfig.path must be one of {YIELD_PATHS}, got {self.path!r}")


YIELD_PATHS = ("plan", "arc", "plan_or_arc")
"""The swept paths ``PedestrianGuard`` may check (``YieldConfig.path``)."""


def arc_poses(
    rear: tuple[float, float, float], direction: int, curvature: float, length: float, step: float = 0.5
) -> np.ndarray:
    """Rear-axle poses (N + 1, 3) along a constant-curvature arc from ``rear``, driven ``direction`` (+1 forward,
    -1 reverse) for ``length`` m in steps of ``step`` (the first row is ``rear`` itself)."""
    s = np.arange(0.0, length + 1e-9, step) * direction
    x0, y0, yaw0 = rear
    yaw = yaw0 + curvature * s
    if abs(curvature) < 1e-9:
        x, y = x0 + s * math.cos(yaw0), y0 + s * math.sin(yaw0)
    else:
        x = x0 + (np.sin(yaw) - math.sin(yaw0)) / curvature
        y = y0 - (np.cos(yaw) - math.cos(yaw0)) / curvature
    return np.stack([x, y, yaw], axis=1)


def creep_times(
    speed: float, length: float, step: float = 0.5, accel: float = 1.5, cap: float = 2.0
) -> np.ndarray:
    """Times (N + 1,) a car at |``speed``| reaches each ``step`` along ``length`` m, accelerating at ``accel`` up
    to ``cap`` m/s (``PathTracker.forecast`` on one straight segment, without a plan's speed profile)."""
    d = np.arange(0.0, length + 1e-9, step)
    v0 = min(abs(speed), cap)
    d_acc = (cap * cap - v0 * v0) / (2 * accel)  # distance to reach the cap
    t_acc = (np.sqrt(v0 * v0 + 2 * accel * np.minimum(d, d_acc)) - v0) / accel
    return t_acc + np.maximum(d - d_acc, 0.0) / cap


def arc_path(
    rear: tuple[float, float, float],
    speed: float,
    wheel_angle: float,
    reverse: bool,
    wheelbase: float,
    length: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The swept path ``YieldConfig.path="arc"`` checks: rear-axle poses (N + 1, 3) along the car's arc at road-wheel
    angle ``wheel_angle`` (rad) in the gear ``reverse`` asks for, over ``length`` m, and the times (N + 1,) a car
    at ``speed`` reaches them (:func:`creep_times`). Everything it reads is in a policy's state and output."""
    poses = arc_poses(rear, -1 if reverse else 1, math.tan(wheel_angle) / wheelbase, length)
    return poses, creep_times(speed, length)


def pedestrians_world(
    obs_peds: np.ndarray, ego: tuple[float, float, float]
) -> list[tuple[np.ndarray, list[np.ndarray]]]:
    """Current world position and candidate world velocities of each observed pedestrian.

    ``obs_peds`` is the env's (K, H, 7) ego-frame history [pos(2), vel(2), acc(2), mask]. Candidate velocities:
    the current one, and for a pedestrian that stands now, the last one it walked with (a walker waiting for the
    car resumes at that velocity as soon as the car moves).
    """
    x, y, yaw = ego
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s], [s, c]])  # ego -> world
    out = []
    for k in range(obs_peds.shape[0]):
        hist = obs_peds[k]
        if hist[-1, 6] < 0.5:
            continue
        pos = rot @ hist[-1, 0:2].astype(np.float64) + np.array([x, y])
        vels_ego = hist[:, 2:4].astype(np.float64)
        valid = hist[:, 6] > 0.5
        v_now = rot @ vels_ego[-1]
        cands = [v_now]
        n_valid = int(valid[::-1].cumprod().sum())
        if n_valid < 2:
            # Just appeared: velocity unknown. Assume it may walk at 1.6 m/s straight at the car.
            cands.append(None)
        elif np.linalg.norm(v_now) < 0.2:
            for h in range(len(hist) - 2, len(hist) - 1 - n_valid, -1):
                v = rot @ vels_ego[h]
                if np.linalg.norm(v) >= 0.2:
                    cands.append(v)
                    break
        out.append((pos, cands))
    return out


class PedestrianGuard:
    """Decides each step whether the car must hold for a pedestrian."""

    def __init__(self, params: VehicleParams, config: YieldConfig | None = None) -> None:
        self.params = params
        self.cfg = config or YieldConfig()
        self.clear_count = self.cfg.clear_steps
        self.rear = -(params.length / 2.0 - params.rear_axle_offset)
        self.front = self.rear + params.length
        self.half_width = params.width / 2.0
        self.times = np.arange(0.0, self.cfg.horizon + 1e-9, self.cfg.dt)

    def reset(self) -> None:
        self.clear_count = self.cfg.clear_steps

    def hazard(
        self,
        obs_peds: np.ndarray,
        ego_centre: tuple[float, float, float],
        swept: np.ndarray,
        times: np.ndarray,
    ) -> bool:
        """Whether a pedestrian may come within the margin of the car at one of the rear-axle poses ``swept``
        (the current pose first, then the path ahead) around the time ``times`` the car is there.

        A pose counts from ``early`` before its forecast time (the car may be faster) to ``late`` after it (the
        car may be slower, e.g. still accelerating), so a pedestrian who crosses the path well before or well
        after the car does not stop it; one who would meet it does.
        """
        peds = pedestrians_world(obs_peds, ego_centre)
        if not peds:
            return False
        cfg = self.cfg
        pts, ts, thr = [], [], []
        base = PEDESTRIAN_RADIUS + cfg.margin
        for pos, cands in peds:
            for v in cands:
                if v is None:
                    # Unknown heading: for now, a disc grown by a second of walking covers every direction.
                    pts.append(pos[None, :])
                    ts.append(np.zeros(1))
                    thr.append(np.array([base + 1.6]))
                    continue
                pts.append(pos[None, :] + self.times[:, None] * v[None, :])
                ts.append(self.times)
                thr.append(np.full(len(self.times), base))
        pts_a, ts_a, thr_a = np.concatenate(pts), np.concatenate(ts), np.concatenate(thr)
        d = box_sdf(pts_a, swept, self.rear, self.front, self.half_width)
        when = (times[:, None] <= ts_a[None, :] + cfg.early) & (times[:, None] >= ts_a[None, :] - cfg.late)
        return bool(((d < thr_a[None, :]) & when).any())

    def must_hold(
        self,
        obs_peds: np.ndarray,
        ego_centre: tuple[float, float, float],
        swept: np.ndarray,
        times: np.ndarray,
    ) -> bool:
        """``hazard`` with hysteresis: once holding, stay until ``clear_steps`` clear steps in a row."""
        if self.hazard(obs_peds, ego_centre, swept, times):
            self.clear_count = 0
            return True
        self.clear_count += 1
        return self.clear_count < self.cfg.clear_steps
