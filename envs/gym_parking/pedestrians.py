"""Pedestrians: scripted walkers that cross or walk along the driving lanes, pause, and do not dodge the car.

Each pedestrian follows a straight walkway from the scene at its own speed, appears at a random start time and
leaves the world at the end of its walk. Some stop for a while mid-way. They never steer around the moving ego car, so
a policy that ignores them hits them. The one courtesy they show: they do not walk into a car that is standing still
(a person waits in front of a stopped car); after waiting ``max_wait`` seconds they turn back, so a stopped car and a
waiting pedestrian never lock each other up. They do not appear out of nowhere right next to the car either: a
walker whose start point is within ``SPAWN_CLEARANCE`` of the ego waits there, unseen, until the car has moved on.

``PedestrianTracker`` keeps the history the observation needs: the last ``H`` positions at the policy rate, from
which velocity and acceleration are finite differences.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .layout import Scene, Walkway

PEDESTRIAN_RADIUS = 0.3
"""Collision radius of a pedestrian, m."""
PEDESTRIAN_HEIGHT = 1.8
"""Height used by the renderer, m."""
BEHAVIOURS: tuple[str, ...] = ("cross", "along", "pause")


@dataclass
class Pedestrian:
    """One walker. Position is a function of its walk and the time it has spent waiting."""

    behaviour: str
    start: np.ndarray
    end: np.ndarray
    speed: float
    start_time: float
    pause_at: float
    """Fraction of the walk at which a ``pause`` walker stops (ignored for the others)."""
    pause_duration: float
    max_wait: float = 3.0
    # Dynamic state
    progress: float = 0.0
    """Metres walked along the walkway (may decrease after turning back)."""
    direction: float = 1.0
    waited: float = 0.0
    paused: float = 0.0
    active: bool = False
    done: bool = False

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    @property
    def heading(self) -> np.ndarray:
        d = self.end - self.start
        return d / max(np.linalg.norm(d), 1e-9)

    @property
    def position(self) -> np.ndarray:
        return self.start + self.heading * self.progress

    def proposed_position(self, dt: float) -> tuple[float, np.ndarray]:
        """Progress and position after walking ``dt`` seconds, ignoring the car."""
        new = self.progress + self.direction * self.speed * dt
        return new, self.start + self.heading * new


@dataclass(frozen=True)
class PedestrianTraffic:
    """How many pedestrians an episode draws, which way they walk and when they set off.

    The defaults are the world's (and the benchmark protocol's). The other settings are a training-time option for
    recording more encounters with walkers (``parking-dataset record --min-pedestrians ...``). The walkers are
    drawn last in ``ParkingEnv.reset``, after the scene and the start pose, so a seed's scene and start do not depend
    on these settings; at the defaults the draws are exactly the world's own.
    """

    min_count: int = 0
    """Fewest pedestrians an episode draws (the count is uniform on ``min_count..max_count``)."""
    start_window_s: float = 12.0
    """Each pedestrian sets off at a time uniform on ``[0, start_window_s]`` s after the episode's start."""
    crossing_share: float = 0.6
    """Probability that a pedestrian crosses the lane between the ego's start and the target slot (the rest walk
    along the lanes)."""

    def check(self, max_count: int) -> None:
        """Raise ``ValueError`` naming the bad setting (``max_count``: the env's pedestrian slots)."""
        if not 0 <= self.min_count <= max_count:
            raise ValueError(
                f"min_pedestrians must be in [0, max_pedestrians={max_count}], got {self.min_count}."
            )
        if not (math.isfinite(self.start_window_s) and self.start_window_s > 0):
            raise ValueError(
                f"pedestrian_start_window_s must be a positive number, got {self.start_window_s}."
            )
        if not 0.0 <= self.crossing_share <= 1.0:
            raise ValueError(f"pedestrian_crossing_share must be in [0, 1], got {self.crossing_share}.")


def spawn_pedestrians(
    scene: Scene,
    rng: np.random.Generator,
    max_count: int,
    ego_xy: tuple[float, float],
    speed_range: tuple[float, float] = (0.5, 1.6),
    traffic: PedestrianTraffic = PedestrianTraffic(),
) -> list[Pedestrian]:
    """Draw ``traffic.min_count``..``max_count`` pedestrians for an episode.

    A share ``traffic.crossing_share`` of them cross the lane between the ego's start and the target slot (they
    cross the ego's path); the rest walk along the lanes, some with a pause.
    """
    if max_count <= 0:
        return []
    n = int(rng.integers(traffic.min_count, max_count + 1))
    target = np.array([scene.target.x, scene.target.y])
    ego = np.asarray(ego_xy, dtype=np.float64)
    lo_x, hi_x = min(ego[0], target[0]) - 4.0, max(ego[0], target[0]) + 4.0
    near = [
        w
        for w in scene.crossings
        if lo_x <= w.start[0] <= hi_x and abs((w.start[1] + w.end[1]) / 2 - (ego[1] + target[1]) / 2) < 12.0
    ] or list(scene.crossings)
    alongs = [
        w for w in scene.alongs if abs((w.start[1] + w.end[1]) / 2 - (ego[1] + target[1]) / 2) < 12.0
    ] or list(scene.alongs)
    peds = []
    for _ in range(n):
        crossing = rng.random() < traffic.crossing_share
        walk: Walkway = (
            near[int(rng.integers(len(near)))] if crossing else alongs[int(rng.integers(len(alongs)))]
        )
        a, b = np.array(walk.start, dtype=np.float64), np.array(walk.end, dtype=np.float64)
        if not crossing:
            # Walk a 10-25 m stretch of the walkway that passes near the action.
            axis = (b - a) / np.linalg.norm(b - a)
            centre_s = float(np.clip(np.dot(target - a, axis) + rng.uniform(-6, 6), 0, np.linalg.norm(b - a)))
            half = float(rng.uniform(5.0, 12.5))
            s0 = max(0.0, centre_s - half)
            s1 = min(float(np.linalg.norm(b - a)), centre_s + half)
            a, b = a + axis * s0, a + axis * s1
        if rng.random() < 0.5:
            a, b = b, a
        behaviour = "cross" if crossing else ("pause" if rng.random() < 0.4 else "along")
        if crossing and rng.random() < 0.3:
            behaviour = "pause"
        peds.append(
            Pedestrian(
                behaviour=behaviour,
                start=a,
                end=b,
                speed=float(rng.uniform(*speed_range)),
                start_time=float(rng.uniform(0.0, traffic.start_window_s)),
                pause_at=float(rng.uniform(0.3, 0.7)),
                pause_duration=float(rng.uniform(1.0, 4.0)),
            )
        )
    return peds


SPAWN_CLEARANCE = 2.0
"""A walker only appears where its disc is at least this far (m) from the ego car, so it is seen before it can
reach a moving car."""
STANDING_CLEARANCE = 0.15
"""A walker keeps this gap (m) to a car that stands still."""


def step_pedestrian(
    ped: Pedestrian, t: float, dt: float, ego_gap: Callable[[np.ndarray], float], ego_stopped: bool
) -> None:
    """Advance one pedestrian by ``dt`` at world time ``t`` (in place).

    ``ego_gap(position)`` is the distance (m) from a walker's disc at ``position`` to the ego footprint (negative
    when they overlap). A walker does not appear within ``SPAWN_CLEARANCE`` of the car, and does not step closer than
    ``STANDING_CLEARANCE`` to it while it stands still (``ego_stopped``): it waits, and turns back after ``max_wait``
    seconds. Steps that lead away from a standing car are always allowed, so a walker is never frozen next to it.
    It does walk into a moving car.
    """
    if ped.done:
        return
    if not ped.active:
        if t + 1e-9 < ped.start_time or ego_gap(ped.position) < SPAWN_CLEARANCE:
            return
        ped.active = True
    if ped.behaviour == "pause" and ped.paused < ped.pause_duration and ped.direction > 0:
        if ped.progress >= ped.pause_at * ped.length:
            ped.paused += dt
            return
    new_progress, new_pos = ped.proposed_position(dt)
    if ego_stopped:
        gap_new = ego_gap(new_pos)
        if gap_new < STANDING_CLEARANCE and gap_new < ego_gap(ped.position):
            ped.waited += dt
            if ped.waited >= ped.max_wait:
                ped.direction = -ped.direction
                ped.waited = 0.0
            return
    ped.waited = 0.0
    ped.progress = new_progress
    if ped.progress >= ped.length or (ped.progress <= 0.0 and ped.direction < 0):
        ped.done = True
        ped.active = False


def nearest_pedestrian_distance(pedestrians: np.ndarray) -> np.ndarray:
    """Distance (m) from the ego centre to the nearest present pedestrian in the newest history row.

    pedestrians (..., K, H, 7): the ``pedestrians`` observation (ego frame, oldest row first; columns x, y, vx, vy,
    ax, ay, mask) -> (...) float64, inf where no pedestrian is present.
    """
    now = np.asarray(pedestrians, dtype=np.float64)[..., -1, :]  # (..., K, 7)
    dist = np.where(now[..., 6] > 0.5, np.hypot(now[..., 0], now[..., 1]), np.inf)
    return dist.min(axis=-1) if dist.shape[-1] else np.full(dist.shape[:-1], np.inf)


class PedestrianTracker:
    """Fixed-size history of pedestrian positions at the policy rate, for the ``pedestrians`` observation."""

    def __init__(self, max_count: int, history: int, dt: float) -> None:
        self.max_count = max_count
        self.history = history
        self.dt = dt
        self.positions = np.zeros((max_count, history, 2), dtype=np.float64)
        self.present = np.zeros((max_count, history), dtype=bool)

    def reset(self) -> None:
        self.positions[:] = 0.0
        self.present[:] = False

    def push(self, peds: list[Pedestrian]) -> None:
        """Record the current positions (oldest sample dropped)."""
        self.positions = np.roll(self.positions, -1, axis=1)
        self.present = np.roll(self.present, -1, axis=1)
        self.positions[:, -1] = 0.0
        self.present[:, -1] = False
        for k, p in enumerate(peds[: self.max_count]):
            if p.active:
                self.positions[k, -1] = p.position
                self.present[k, -1] = True

    def observation(self, ego_x: float, ego_y: float, ego_yaw: float) -> np.ndarray:
        """(K, H, 7) float32: ego-frame position (2), velocity (2), acceleration (2), mask (1), oldest first.

        Velocities and accelerations are backward differences of the positions; where a needed earlier sample is
        missing they are zero. Rows of absent pedestrians are all zero.
        """
        c, s = math.cos(ego_yaw), math.sin(ego_yaw)
        rot = np.array([[c, s], [-s, c]])  # world -> ego
        rel = (self.positions - np.array([ego_x, ego_y])) @ rot.T
        mask = self.present.astype(np.float64)
        vel = np.zeros_like(rel)
        acc = np.zeros_like(rel)
        both = self.present[:, 1:] & self.present[:, :-1]
        # Velocities in the world frame, then rotated: the ego's own motion must not leak into pedestrian velocity.
        vel_w = np.zeros_like(self.positions)
        vel_w[:, 1:] = np.where(
            both[..., None], (self.positions[:, 1:] - self.positions[:, :-1]) / self.dt, 0.0
        )
        vel = vel_w @ rot.T
        three = both[:, 1:] & both[:, :-1]
        acc_w = np.zeros_like(self.positions)
        acc_w[:, 2:] = np.where(three[..., None], (vel_w[:, 2:] - vel_w[:, 1:-1]) / self.dt, 0.0)
        acc = acc_w @ rot.T
        out = np.concatenate([rel, vel, acc, mask[..., None]], axis=-1)
        out[~self.present] = 0.0
        return out.astype(np.float32)
