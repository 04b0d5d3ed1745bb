"""The scripted expert driver: plan once per episode, track the path, yield to pedestrians, correct at the end.

Usage::

    env = gym.make("gym_parking/Perpendicular-v0", use_cameras=False, render_mode=None)
    expert = ParkingExpert()
    obs, info = env.reset(seed=0)
    expert.reset(env)                    # plans for this episode (reads the scene and the start pose)
    while True:
        obs, reward, terminated, truncated, info = env.step(expert.act(obs))
        if terminated or truncated:
            break

``act`` only reads the observation (ego pose from the ``goal`` entry and the known slot, speed/steer/gear from
``agent_pos``, pedestrians from ``pedestrians``); the static scene is read once at ``reset``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np

from ..env import ParkingEnv, slot_errors
from ..vehicle import VehicleParams, gear_change_pending, wrap_angle
from .controller import (
    PathTracker,
    PedestrianGuard,
    TrackerConfig,
    YieldConfig,
    arc_path,
    arc_poses,
    speed_limit_pedal,
)
from .geometry import ClearanceMap, centre_to_rear, footprint_template
from .planner import OPENING_LENGTH, GoalSpec, Planner, PlannerConfig, PlanResult


class Snapper(Protocol):
    """Anything that rounds an action onto the dataset's action bins (``gym_parking.action_bins.ActionBins``)."""

    def snap(self, action: np.ndarray) -> np.ndarray: ...


def _attempts(coarse: PlannerConfig, first: str, second: str) -> tuple[PlannerConfig, ...]:
    """Planner attempts, tried in order until one finds a path.

    A coarse search (1 m arcs, half-metre cells) is fast; a fine one (half-metre arcs, quarter-metre cells) finds
    the forward/back wiggles a parallel slot next to a planter needs, which coarse cells merge away; the later
    attempts allow the car closer to obstacles (tight spots, or a re-plan after a drift). Growing the tree from
    the start or from the goal suits different cases (measured: from the start for perpendicular slots, from the
    goal for parallel ones), so both are tried.
    """
    fine = replace(coarse, step_length=0.5, xy_resolution=0.25, max_expansions=1500)
    return (
        replace(coarse, search=first),
        replace(coarse, search=second),
        replace(fine, search=first),
        replace(fine, search=first, margin=coarse.margin - 0.04),
        replace(fine, search=second),
        replace(fine, margin=max(0.08, coarse.margin - 0.07), max_expansions=2500, search="both"),
    )


# Budgets are in expansions (deterministic: the same episode plans the same path on a busy machine).
_COARSE = {"max_expansions": 300}
PERPENDICULAR_PLANNER = _attempts(PlannerConfig(turn_radius=4.7, margin=0.2, **_COARSE), "forward", "reverse")
PARALLEL_PLANNER = _attempts(
    PlannerConfig(turn_radius=4.6, margin=0.15, soft_clearance=0.4, **_COARSE), "reverse", "forward"
)


@dataclass(frozen=True)
class ExpertConfig:
    """Everything tunable about the expert."""

    perpendicular: tuple[PlannerConfig, ...] = PERPENDICULAR_PLANNER
    """Planner attempts for perpendicular slots, tried in order until one finds a path."""
    parallel: tuple[PlannerConfig, ...] = PARALLEL_PLANNER
    perpendicular_runways: tuple[float, ...] = (-3.0, -2.2, -1.5)
    """Final straight reversed into a perpendicular slot (reverse-in parking), m."""
    parallel_runways: tuple[float, ...] = (1.5, 0.8, 0.0)
    """Final straight into a parallel slot: forward after reversing in deeper, or none, m."""
    runway_bonus: float = 1.0
    """Cost credit per metre of final runway (a straight finish settles the heading)."""
    tracker: TrackerConfig = field(default_factory=TrackerConfig)
    yielding: YieldConfig = field(default_factory=YieldConfig)
    region_margin: float = 9.0
    """The planner's map spans the start and the goal plus this much, m."""
    correct_position: float = 0.3
    """After the path, re-plan a correction if the centre is further than this from the slot centre, m ..."""
    correct_heading_deg: float = 0.35
    """... or the heading is off by more than this, deg."""
    max_replans: int = 4
    brake_before_shift: bool = True
    """A gear change asked for while the car still moves becomes a full brake in the engaged gear
    (:func:`wrong_gear_to_brake`). The expert alone never asks for one, so this only changes labels of states a
    DAgger policy drove to; False gives the labels of DAgger sets recorded before session 18."""
    replan_while_moving: bool = False
    """When the moving car is off the tracker's deviation limits, or rolls against the gear of the plan's current
    segment (a policy that drove on past a cusp), re-plan at once from where it is, and follow the new path without
    a stop if its first segment goes the way the car rolls and is longer than its stopping distance
    (``PathTracker(flying_start=True)``); otherwise brake to a standstill and re-plan there, as without it. The
    expert driving alone never gets there, so this only changes labels of states a DAgger policy drove to: the
    labels say what a fresh plan from the car's state would do, not what the old plan, which the policy cannot
    see, wanted. False gives the labels of the DAgger sets of sessions 11-24."""
    moving_replan_interval: int = 5
    """... after a fresh path that starts the other way (or none), steps before the next try on the move."""
    obstacle_slow_speed: float = 0.0
    """Speed limit near obstacles, m/s (0: off, the expert of every set before session 53). Where the car's
    outline, inflated by ``obstacle_slow_margin`` and swept ``obstacle_slow_lookahead`` m along its current arc (the
    road-wheel angle it has, in the gear it moves in, or asks for at a standstill), meets a static obstacle, the
    pedal is at most the tracker's speed law towards the limit (:func:`~gym_parking.expert.controller.speed_limit_pedal`).
    The same rule as the policy's ``obstacle_slow_speed`` (session 52), here on the scene's geometry rather than a
    BEV raster, so a policy trained on these labels sees slowed approaches the rule would make."""
    obstacle_slow_lookahead: float = 2.0
    """... metres of arc swept, past the pose the car stands at."""
    obstacle_slow_margin: float = 0.3
    """... how far the outline is inflated, m."""
    obstacle_slow_goal_radius: float = 1.5
    """... no limit within this distance of the slot centre, m (0: everywhere)."""

    def __post_init__(self) -> None:
        for name in ("obstacle_slow_speed", "obstacle_slow_margin", "obstacle_slow_goal_radius"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"ExpertConfig.{name} must be a finite number >= 0, got {v}")
        if not (math.isfinite(self.obstacle_slow_lookahead) and self.obstacle_slow_lookahead > 0):
            raise ValueError(
                f"ExpertConfig.obstacle_slow_lookahead must be a positive length, m, got {self.obstacle_slow_lookahead}"
            )


def expert_config_from_dict(data: dict[str, Any]) -> ExpertConfig:
    """An ``ExpertConfig`` with the fields of ``data`` replaced (a JSON-able dict, e.g. from a command line:
    ``{"yielding": {"path": "arc"}, "max_replans": 6}``); a nested dict replaces fields of a nested dataclass
    (``yielding``, ``tracker``). Unknown names raise a ValueError that names them."""
    import dataclasses

    def build(base: Any, values: dict[str, Any], where: str) -> Any:
        names = {f.name for f in dataclasses.fields(base)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ValueError(f"{where} has no field(s) {unknown}; fields: {sorted(names)}")
        changes = {}
        for k, v in values.items():
            cur = getattr(base, k)
            if isinstance(v, dict) and dataclasses.is_dataclass(cur):
                changes[k] = build(cur, v, f"{where}.{k}")
            else:
                changes[k] = tuple(v) if isinstance(cur, tuple) and isinstance(v, list) else v
        return replace(base, **changes)

    return build(ExpertConfig(), dict(data), "ExpertConfig")


def with_opening_margin(
    config: ExpertConfig,
    margin: float,
    length: float = OPENING_LENGTH,
    scenarios: tuple[str, ...] = ("parallel",),
) -> ExpertConfig:
    """``config`` with each planner attempt of ``scenarios`` first tried with a hard clearance of ``margin`` m over
    the first ``length`` m of the path (``PlannerConfig.opening_margin``, which refuses a margin not above the
    attempt's own), then, if none of those finds a path, as before. Inside the slot the attempts keep their own
    margins, so the expert still parks where it did."""
    changes = {}
    for scenario in scenarios:
        if scenario not in ("perpendicular", "parallel"):
            raise ValueError(f"Unknown scenario {scenario!r} for the opening margin")
        attempts = getattr(config, scenario)
        held = tuple(replace(pc, opening_margin=margin, opening_length=length) for pc in attempts)
        changes[scenario] = held + attempts
    return replace(config, **changes)


def ego_pose_from_obs(
    obs: dict[str, Any], slot_x: float, slot_y: float, slot_yaw: float
) -> tuple[float, float, float]:
    """Body-centre world pose of the ego from the observation's ``goal`` (slot centre and heading, ego frame)."""
    gx, gy, gpsi = (float(v) for v in obs["goal"])
    yaw = float(wrap_angle(slot_yaw - gpsi))
    c, s = math.cos(yaw), math.sin(yaw)
    return slot_x - (c * gx - s * gy), slot_y - (s * gx + c * gy), yaw


def wrong_gear_to_brake(
    action: tuple[float, float, float], gear: int, speed: float, params: VehicleParams
) -> tuple[float, float, float]:
    """The expert's action [throttle_brake, steer, reverse] with a gear change asked for while the car still moves
    turned into a full brake in the engaged gear.

    The vehicle engages a requested gear only at a standstill (``vehicle.step_vehicle``); until then a throttle
    drives the car on in the gear it is in, the opposite of what the tracker meant. The expert driving on its own
    never asks for that (it brakes to a stop at each cusp and shifts there), but when a DAgger policy drives on
    past a cusp, the tracker is already on the next segment and would label the frames "other gear, throttle";
    a policy that learns them accelerates the wrong way. Braking first, then shifting at the stop, is the expert's
    own pattern.
    """
    if gear_change_pending(action[2], gear, speed, params):
        return -1.0, action[1], float(gear == 1)
    return action


class ParkingExpert:
    """Scripted driver for ``ParkingEnv``: Reeds-Shepp / hybrid A* planning, path tracking, pedestrian yielding.

    Args:
        config: tuning (planner attempts, tracker gains, yielding); defaults are the measured ones.
        snap: round every action onto action bins before returning it: an ``ActionBins`` (or anything with a
            ``snap(action)`` method), ``True`` for ``gym_parking.action_bins.DEFAULT_ACTION_BINS``, or None/False
            for raw controls. The dataset records (and the env executes) snapped controls, so the expert is
            measured with them.
    """

    def __init__(self, config: ExpertConfig | None = None, snap: Snapper | bool | None = None) -> None:
        self.config = config or ExpertConfig()
        if snap is True:
            from ..action_bins import DEFAULT_ACTION_BINS

            snap = DEFAULT_ACTION_BINS
        self.snap: Snapper | None = snap or None
        self.env: ParkingEnv | None = None
        self._clear_episode_state()

    def _clear_episode_state(self) -> None:
        """Forget the last episode's plan, timers and counters (at construction and at every ``reset``)."""
        self.tracker: PathTracker | None = None
        self.last_plan: PlanResult | None = None
        self.plan_time = 0.0
        self.act_time = 0.0
        self.steps = 0
        self.replans = 0
        self.holds = 0
        self.failed_plan = False
        self._moving_replan_wait = 0
        self.last_reason = ""
        """Why the last action: one of ``controller.TRACKER_REASONS``, "yield" (held for a pedestrian), "shift" (a
        gear change asked for on the move, braked), "slow" (the pedal lowered by ``obstacle_slow_speed``) or
        "no_plan"."""

    def planned_path_xy(self) -> np.ndarray | None:
        """(N, 2) world body-centre points of the path the expert is following now (for drawing), or None."""
        if self.tracker is None:
            return None
        path, off = self.tracker.path, self.params.rear_axle_offset
        return np.stack([path.x + off * np.cos(path.yaw), path.y + off * np.sin(path.yaw)], axis=1)

    # ------------------------------------------------------------------ episode setup
    def reset(self, env: Any) -> None:
        """Plan for the env's current episode (call right after ``env.reset``); ``env`` may be wrapped."""
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        if not isinstance(u, ParkingEnv) or u.scene is None:
            raise TypeError("ParkingExpert.reset needs a ParkingEnv (or a wrapper of one) after env.reset().")
        self.env = u
        self.params: VehicleParams = u.params
        scene = u.scene
        t = scene.target
        self.slot = (t.x, t.y, t.yaw)
        self.scenario = scene.scenario
        cfg = self.config
        if self.scenario == "perpendicular":
            self.planner_configs, runways = cfg.perpendicular, cfg.perpendicular_runways
        else:
            self.planner_configs, runways = cfg.parallel, cfg.parallel_runways
        self.goal_centre = (t.x, t.y, t.yaw)
        self.goal = GoalSpec(
            centre_to_rear(t.x, t.y, t.yaw, self.params.rear_axle_offset), runways, cfg.runway_bonus
        )
        e = u.ego
        m = cfg.region_margin
        region = (min(e.x, t.x) - m, min(e.y, t.y) - m, max(e.x, t.x) + m, max(e.y, t.y) + m)
        t0 = time.perf_counter()
        self.cmap = ClearanceMap(scene, region=region)
        self._template = footprint_template(self.params)
        self.guard = PedestrianGuard(self.params, cfg.yielding)
        self._clear_episode_state()
        self._plan_from(centre_to_rear(e.x, e.y, e.yaw, self.params.rear_axle_offset))
        # Planning time of the episode includes building the clearance map.
        self.plan_time = time.perf_counter() - t0

    def _plan_from(self, rear: tuple[float, float, float]) -> bool:
        """Plan from a rear-axle pose with the attempts of this scenario; False if none finds a path."""
        res = self._search(rear)
        if res.path is None:
            self.failed_plan = True
            self.tracker = None
            return False
        self.tracker = PathTracker(res.path, self.params, self.config.tracker)
        return True

    def _search(self, rear: tuple[float, float, float]) -> PlanResult:
        """The first path the scenario's planner attempts find from a rear-axle pose (timed into plan_time)."""
        t0 = time.perf_counter()
        for pc in self.planner_configs:
            res = Planner(self.cmap, self.params, pc).plan(rear, self.goal)
            if res.path is not None:
                break
        self.plan_time += time.perf_counter() - t0
        self.last_plan = res
        return res

    def _replan_moving(self, rear: tuple[float, float, float], speed: float, gear: int) -> bool:
        """Re-plan from where the moving car is (``ExpertConfig.replan_while_moving``) and keep the new path only
        if its first gear segment goes the way the car rolls, in the engaged gear, and is longer than the car
        needs to stop at the tracker's planned deceleration (the path is then followed without a stop). Otherwise
        the current tracker stays (it brakes) and False is returned."""
        res = self._search(rear)
        path = res.path
        if path is None:
            return False
        tracker = PathTracker(path, self.params, self.config.tracker, flying_start=True)
        direction = int(path.direction[0])
        a, b = tracker.segments[0]
        stopping = speed * speed / (2.0 * self.config.tracker.decel)
        if (
            direction * speed <= 0
            or (gear == 1) != (direction < 0)
            or float(path.s[b] - path.s[a]) <= stopping
        ):
            return False
        self.tracker = tracker
        return True

    # ------------------------------------------------------------------ acting
    def act(self, obs: dict[str, Any]) -> np.ndarray:
        """The action (3,) float32 [throttle_brake, steer, reverse] for this observation (snapped if configured)."""
        t0 = time.perf_counter()
        planning_before = self.plan_time
        a = self._act(obs)
        if self.snap is not None:
            a = np.asarray(self.snap.snap(a), dtype=np.float32)
        # Per-step cost without re-planning (that is counted in plan_time).
        self.act_time += time.perf_counter() - t0 - (self.plan_time - planning_before)
        self.steps += 1
        return a

    def _act(self, obs: dict[str, Any]) -> np.ndarray:
        p = self.params
        speed, _, steer, gear_f = (float(v) for v in obs["agent_pos"])
        gear = int(round(gear_f))
        centre = ego_pose_from_obs(obs, *self.slot)
        rear = centre_to_rear(*centre, p.rear_axle_offset)
        tr = self.tracker
        if tr is None:
            self.last_reason = "no_plan"
            return np.array([-1.0, steer / p.max_steer, float(gear)], dtype=np.float32)
        hurry = self._inside_success_box(centre)
        out = tr.step(rear, speed, steer, gear, hurry)
        standing = abs(speed) < p.standstill_speed
        self._moving_replan_wait = 0 if standing else max(0, self._moving_replan_wait - 1)
        if out.replan and standing and self.replans < self.config.max_replans:
            self.replans += 1
            if self._plan_from(rear):
                out = self.tracker.step(rear, speed, steer, gear, hurry)
        elif (
            self.config.replan_while_moving
            and not standing
            and self._moving_replan_wait == 0
            and self.replans < self.config.max_replans
            and (out.replan or gear_change_pending(out.reverse, gear, speed, p))
        ):
            # Off the path, or rolling against the plan's gear (the label would brake to a standstill): plan
            # afresh from here and follow the new path on the move if it starts the way the car rolls.
            if self._replan_moving(rear, speed, gear):
                self.replans += 1
                out = self.tracker.step(rear, speed, steer, gear, hurry)
            else:
                # Brake as before; try again a little further on (or re-plan once the car stands).
                self._moving_replan_wait = self.config.moving_replan_interval
        if out.done and self.tracker is tr and self.replans < self.config.max_replans:
            pe, oe = self._goal_errors(centre)
            if pe > self.config.correct_position:
                self.replans += 1
                if self._plan_from(rear):
                    out = self.tracker.step(rear, speed, steer, gear, hurry)
            elif oe > self.config.correct_heading_deg:
                # Close but skewed: straighten up with a short out-and-back along the slot axis, starting in
                # the gear opposite to the last move (so the car re-enters the slot as before).
                self.replans += 1
                last_dir = int(tr.path.direction[-1])
                t0 = time.perf_counter()
                path = self._shuffle_planner().shuffle(rear, self.goal.pose, -last_dir)
                self.plan_time += time.perf_counter() - t0
                if path is not None:
                    self.tracker = PathTracker(path, self.params, self.config.tracker)
                    out = self.tracker.step(rear, speed, steer, gear, hurry)
        if self.tracker is None:
            # A re-plan found no path (the car is somewhere the planner cannot leave, e.g. after a policy drove it
            # there): stand still with the wheel where it is.
            self.last_reason = "no_plan"
            return np.array([-1.0, steer / p.max_steer, float(gear)], dtype=np.float32)
        pedal = out.pedal
        self.last_reason = out.reason
        if self.config.obstacle_slow_speed > 0 and not self.tracker.finished:
            limited = self._obstacle_slow(rear, centre, speed, steer, pedal, out.reverse)
            if limited < pedal:
                pedal = limited
                self.last_reason = "slow"
        if not self.tracker.finished:
            swept, times = self._yield_path(rear, speed, steer, out.reverse)
            if self.guard.must_hold(obs["pedestrians"], centre, swept, times):
                if pedal > -1.0 or abs(speed) >= p.standstill_speed:
                    self.holds += 1
                pedal = -1.0
                self.last_reason = "yield"
        action = (pedal, float(np.clip(out.steer, -1.0, 1.0)), 1.0 if out.reverse else 0.0)
        if self.config.brake_before_shift:
            braked = wrong_gear_to_brake(action, gear, speed, p)
            if braked != action:
                self.last_reason = "shift"
            action = braked
        return np.array(action, dtype=np.float32)

    def _obstacle_slow(
        self,
        rear: tuple[float, float, float],
        centre: tuple[float, float, float],
        speed: float,
        steer: float,
        pedal: float,
        reverse: bool,
    ) -> float:
        """The pedal under ``ExpertConfig.obstacle_slow_speed``: ``pedal`` itself, or the speed law's lower pedal
        where the car moves (or pulls away) and its outline swept along its arc comes within the margin of an
        obstacle, away from the slot."""
        cfg, p = self.config, self.params
        moving = abs(speed) >= p.standstill_speed
        if not moving and pedal <= 0.0:
            return pedal
        if math.hypot(centre[0] - self.slot[0], centre[1] - self.slot[1]) <= cfg.obstacle_slow_goal_radius:
            return pedal
        direction = (-1 if speed < 0 else 1) if moving else (-1 if reverse else 1)
        poses = arc_poses(
            rear, direction, math.tan(steer) / p.wheelbase, cfg.obstacle_slow_lookahead, step=0.25
        )[1:]
        if not (self.cmap.pose_clearance(poses, self._template) < cfg.obstacle_slow_margin).any():
            return pedal
        return min(pedal, speed_limit_pedal(speed, cfg.obstacle_slow_speed, p, cfg.tracker))

    def _swept(self, rear: tuple[float, float, float], speed: float) -> tuple[np.ndarray, np.ndarray]:
        """Rear-axle poses the car occupies now and along its path ahead, with the forecast times it gets there."""
        tr = self.tracker
        idx, times = tr.forecast(speed, self.config.yielding.lookahead)
        poses = np.stack([tr.path.x[idx], tr.path.y[idx], tr.path.yaw[idx]], axis=1)
        return np.concatenate([np.array([rear]), poses], axis=0), np.concatenate([[0.0], times])

    def _yield_path(
        self, rear: tuple[float, float, float], speed: float, steer: float, reverse: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """The poses and times the pedestrian guard checks (``YieldConfig.path``): the plan's swept path, the
        car's arc at the road-wheel angle ``steer`` (rad) in the gear the control asks for (``reverse``), or both
        (their poses and times joined, so a hazard on either holds)."""
        which = self.config.yielding.path
        if which == "plan":
            return self._swept(rear, speed)
        arc, arc_t = arc_path(
            rear, speed, steer, reverse, self.params.wheelbase, self.config.yielding.lookahead
        )
        if which == "arc":
            return arc, arc_t
        swept, times = self._swept(rear, speed)
        return np.concatenate([swept, arc]), np.concatenate([times, arc_t])

    def _goal_errors(self, centre: tuple[float, float, float]) -> tuple[float, float]:
        """(position error m, orientation error deg) of a body-centre pose against the target slot."""
        t = self.env.scene.target
        _, _, pe, oe = slot_errors(*centre, t.x, t.y, t.yaw, self.env.either_heading)
        return pe, oe

    def _shuffle_planner(self) -> Planner:
        """A planner with the last (smallest) margin, for the short correction moves inside the slot."""
        return Planner(self.cmap, self.params, self.planner_configs[-1])

    def _inside_success_box(self, centre: tuple[float, float, float]) -> bool:
        """Whether the env would count a standstill here towards success (its tolerances, slightly shrunk)."""
        t, tol = self.env.scene.target, self.env.tolerance
        lon, lat, _, oe = slot_errors(*centre, t.x, t.y, t.yaw, self.env.either_heading)
        return (
            abs(lon) <= tol.longitudinal + 0.1 and abs(lat) <= tol.lateral + 0.1 and oe <= tol.yaw_deg + 1.0
        )


@dataclass
class EpisodeRecord:
    """Outcome of one expert episode."""

    scenario: str
    seed: int
    success: bool
    collision: bool
    timeout: bool
    termination: str | None
    position_error: float
    orientation_error: float
    parking_time: float
    steps: int
    plan_time: float
    """Wall time spent planning (first plan + re-plans), s."""
    step_time: float
    """Mean wall time of ``act`` per step, s."""
    replans: int
    holds: int
    """Steps the car was held for pedestrians."""
    collided_with: list[str]


def run_expert_episodes(
    scenario: str = "perpendicular",
    episodes: int = 200,
    seed: int = 0,
    max_pedestrians: int = 4,
    slot_split: str = "all",
    snap: Snapper | bool | None = True,
    config: ExpertConfig | None = None,
    env_kwargs: dict | None = None,
    progress: bool = False,
) -> list[EpisodeRecord]:
    """Run the expert for ``episodes`` episodes with seeds ``seed, seed+1, ...`` on the state-only env.

    Args:
        scenario: ``perpendicular`` or ``parallel``.
        episodes, seed: the sweep; episode k uses ``env.reset(seed=seed + k)``.
        max_pedestrians, slot_split: env options (``slot_split``: ``train`` / ``eval`` / ``all``).
        snap: action bins to snap the controls to (default: the dataset's bins), or None for raw controls.
        config: expert tuning.
        env_kwargs: further ``ParkingEnv`` keyword arguments.
        progress: print one line per episode.
    """
    import gymnasium as gym

    from gym_parking import GYM_IDS  # importing the package registers the ids

    env = gym.make(
        GYM_IDS[scenario],
        use_cameras=False,
        render_mode=None,
        max_pedestrians=max_pedestrians,
        slot_split=slot_split,
        **(env_kwargs or {}),
    )
    expert = ParkingExpert(config, snap=snap)
    records = []
    for k in range(episodes):
        ep_seed = seed + k
        obs, info = env.reset(seed=ep_seed)
        expert.reset(env)
        steps = 0
        while True:
            obs, _, terminated, truncated, info = env.step(expert.act(obs))
            steps += 1
            if terminated or truncated:
                break
        records.append(
            EpisodeRecord(
                scenario=scenario,
                seed=ep_seed,
                success=bool(info["is_success"]),
                collision=bool(info["is_collision"]),
                timeout=bool(info["is_timeout"]) or (bool(truncated) and not terminated),
                termination=info["termination"] or ("timeout" if truncated else None),
                position_error=float(info["position_error"]),
                orientation_error=float(info["orientation_error"]),
                parking_time=float(info["elapsed_time"]),
                steps=steps,
                plan_time=expert.plan_time,
                step_time=expert.act_time / max(1, expert.steps),
                replans=expert.replans,
                holds=expert.holds,
                collided_with=list(info["collided_with"]),
            )
        )
        if progress:
            r = records[-1]
            print(
                f"[{scenario} seed {ep_seed}] {r.termination} PE {r.position_error:.3f} OE {r.orientation_error:.3f} "
                f"t {r.parking_time:.1f}s plan {1e3 * r.plan_time:.0f}ms replans {r.replans} holds {r.holds}",
                flush=True,
            )
    env.close()
    return records


def summarize(records: list[EpisodeRecord], pe_target: float = 0.5, oe_target: float = 0.5) -> dict[str, Any]:
    """Aggregate figures of a sweep: SR/CR/TR (%), PE/OE (means over successes), share of all episodes that
    succeed within ``pe_target`` m and ``oe_target`` deg, parking time (s) and timing (ms)."""
    n = len(records)
    if n == 0:
        return {"episodes": 0}
    ok = [r for r in records if r.success]
    pe = np.array([r.position_error for r in ok]) if ok else np.zeros(0)
    oe = np.array([r.orientation_error for r in ok]) if ok else np.zeros(0)
    plan = np.array([r.plan_time for r in records]) * 1e3
    return {
        "episodes": n,
        "success_rate": 100.0 * len(ok) / n,
        "collision_rate": 100.0 * sum(r.collision for r in records) / n,
        "timeout_rate": 100.0 * sum(r.timeout for r in records) / n,
        "out_of_map_rate": 100.0 * sum(r.termination == "out_of_map" for r in records) / n,
        "position_error": float(pe.mean()) if ok else float("nan"),
        "orientation_error": float(oe.mean()) if ok else float("nan"),
        "within_target": 100.0 * float(((pe < pe_target) & (oe < oe_target)).sum()) / n,
        "parking_time": float(np.mean([r.parking_time for r in ok])) if ok else float("nan"),
        "plan_ms_mean": float(plan.mean()),
        "plan_ms_p95": float(np.percentile(plan, 95)),
        "plan_ms_max": float(plan.max()),
        "step_ms_mean": 1e3 * float(np.mean([r.step_time for r in records])),
        "hold_steps_mean": float(np.mean([r.holds for r in records])),
        "failures": [
            {
                "seed": r.seed,
                "termination": r.termination,
                "pe": r.position_error,
                "oe": r.orientation_error,
                "collided_with": r.collided_with,
            }
            for r in records
            if not r.success
        ],
        "imprecise": [
            {"seed": r.seed, "pe": r.position_error, "oe": r.orientation_error}
            for r in ok
            if not (r.position_error < pe_target and r.orientation_error < oe_target)
        ],
    }
