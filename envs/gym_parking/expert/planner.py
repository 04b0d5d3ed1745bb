"""Path planner: a hybrid A* search over the scene's clearance map, closed by Reeds-Shepp shots from ``rsplan``.

Why this design:
- ``rsplan`` (MIT, pure Python + numpy) solves the obstacle-free Reeds-Shepp problem: all 48 path words of
  curve/straight pieces with cusps at one turning radius. Its public ``curves`` functions give every valid word for
  a pose pair (about 6 on average, 0.5 ms), not only the shortest, so a shot can fall back to a longer word that
  clears the obstacles. We convert its segments to our ``Primitive`` (curvature from ``type``, gear from
  ``direction``, ``abs(length)``: the sign of ``Segment.length`` is not the gear) and check that they reach the goal.
- Reeds-Shepp alone only finds paths whose shape happens to miss the parked cars. The hybrid A* (continuous
  poses, discretised into cells for duplicate detection, arcs at five curvatures in both gears) grows a tree and
  tries a Reeds-Shepp shot from the nodes it pops, so it finds multi-move manoeuvres (3-point turns,
  forward/back wiggles in a parallel slot) only where they are needed. The tree grows from the start, or from the
  goal (planning the way out of the slot, then reversing it: the tight part of a parallel manoeuvre is next to
  the slot, where a tree rooted there branches most). A shortcut pass then replaces weaving tree arcs by one word
  where that is cheaper.
- Paths end with a straight "runway" into the goal where there is room, driven in the final gear: the tracker
  needs a straight stretch to settle the heading below the 0.5 deg target.
- Collision checks run against a distance field of the static boxes (``ClearanceMap``) with a margin; budgets are
  counted in expansions so that an episode plans the same path however busy the machine is.
- An optional wider margin for the path's first metres (``opening_margin``) is a test on each complete candidate
  (a shot with the branch it completes, and each shortcut), not a cost: a cost hardly moves a greedy search,
  a rejected candidate makes it look further.

All poses here are REAR-AXLE poses (see ``geometry``).
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from rsplan import curves, helpers

from ..vehicle import VehicleParams, wrap_angle
from .geometry import (
    CarChecker,
    ClearanceMap,
    Primitive,
    SampledPath,
    merge_primitives,
    primitives_end,
    sample_primitives,
)

OPENING_LENGTH = 4.0
"""Default driven distance from a plan's start held to ``PlannerConfig.opening_margin``, m: about the first 3 s of
the street's opening, where a learned driver's steer lag meets the parked cars."""

_RS_FAMILIES = (curves.csc, curves.ccc, curves.cccc, curves.ccsc, curves.cscc, curves.ccscc)


def reeds_shepp_words(
    start: tuple[float, float, float], goal: tuple[float, float, float], radius: float, tol: float = 1e-3
) -> list[list[Primitive]]:
    """Every valid Reeds-Shepp path from ``start`` to ``goal`` at turning radius ``radius``, as primitives.

    Words whose integrated end misses the goal by more than ``tol`` (m / rad) are dropped, so a numerical corner
    case of the library can never hand the tracker a path that does not end at the goal.
    """
    x, y, phi = helpers.change_base(start, goal)
    words: list[list[Primitive]] = []
    for family in _RS_FAMILIES:
        for path in family(start, goal, 1.0, x, y, phi, radius):
            prims = []
            for seg in path.segments:
                k = 0.0 if seg.type == "straight" else (1.0 if seg.type == "left" else -1.0) / radius
                prims.append(Primitive(k, int(seg.direction), abs(float(seg.length))))
            prims = merge_primitives(prims)
            if not prims:
                continue
            ex, ey, eyaw = primitives_end(start, prims)
            if math.hypot(ex - goal[0], ey - goal[1]) > tol or abs(wrap_angle(eyaw - goal[2])) > tol:
                continue
            words.append(prims)
    return words


@dataclass(frozen=True)
class PlannerConfig:
    """Tuning of the planner (distances in m)."""

    turn_radius: float = 4.7
    """Planning radius of the rear axle. The car can do 4.14 m; the margin absorbs the steer-rate lag."""
    margin: float = 0.2
    """Hard clearance between the car outline and any obstacle along the path."""
    soft_clearance: float = 0.6
    """Below this clearance a path pays ``clearance_weight`` per metre and metre of intrusion."""
    clearance_weight: float = 4.0
    reverse_weight: float = 0.2
    """Extra cost per metre driven in reverse."""
    cusp_cost: float = 3.0
    """Cost of a gear change (a stop and a restart), metres-equivalent."""
    steer_change_cost: float = 0.5
    """Cost of a curvature change from zero to full lock without stopping."""
    step_length: float = 1.0
    """Length of a search arc."""
    xy_resolution: float = 0.5
    yaw_resolution: float = math.radians(7.5)
    heuristic_weight: float = 1.6
    """Weighted A*: f = g + w h (greedier, much faster; the shortcut pass recovers most of the lost quality)."""
    max_expansions: int = 4000
    """Search budget in node expansions (deterministic)."""
    time_limit: float | None = None
    """Optional cap on the search's wall time, s. Off by default: a wall-clock cut-off would make the plan (and so
    a recorded episode) depend on the machine's load; the expansion budget bounds the search deterministically."""
    extra_expansions: int = 8
    """Expansions after the first solution, looking for a cheaper one."""
    shot_distance: float = 25.0
    """Only try Reeds-Shepp shots from nodes this close to the goal."""
    shot_all_first: int = 16
    """Shots from each of the first expansions, then from every ``shot_every``-th (a shot costs ~10 expansions)."""
    shot_every: int = 3
    check_step: float = 0.2
    """Sampling step of collision checks along a path, m."""
    search: str = "both"
    """``reverse`` (grow the tree from the goal), ``forward`` (from the start) or ``both`` (reverse, then forward)."""
    opening_margin: float | None = None
    """Hard clearance over the path's first ``opening_length`` metres (driving order), where the start pose itself
    keeps it; None: ``margin`` there too. A wider opening leaves room for a learned driver that lags the expert's
    steering by a few steps (``bench/expert_clearance.py``); inside the slot the plain ``margin`` still applies."""
    opening_length: float = OPENING_LENGTH
    """Driven distance from the start over which ``opening_margin`` applies, m."""

    def __post_init__(self) -> None:
        om = self.opening_margin
        if om is not None and not (math.isfinite(om) and om > self.margin):
            raise ValueError(
                f"opening_margin: the opening margin must be a number above the attempt's margin ({self.margin} m), "
                f"got {om}"
            )


@dataclass(frozen=True)
class GoalSpec:
    """The goal: the final rear-axle pose and the allowed final straight runways into it.

    ``runways`` are signed lengths: > 0 the runway is driven forward into the goal, < 0 in reverse, 0 = none.
    They are tried together; the cost decides (longer runways earn ``runway_bonus`` per metre).
    """

    pose: tuple[float, float, float]
    runways: tuple[float, ...]
    runway_bonus: float = 1.0


@dataclass
class PlanResult:
    """A planned path (or none), with search statistics."""

    path: SampledPath | None
    cost: float
    expansions: int
    shots: int
    time: float
    primitives: list[Primitive] = field(default_factory=list)


class Planner:
    """Hybrid A* with Reeds-Shepp shots over a ``ClearanceMap``."""

    def __init__(
        self, cmap: ClearanceMap, params: VehicleParams, config: PlannerConfig | None = None
    ) -> None:
        self.cmap = cmap
        self.params = params
        self.config = config or PlannerConfig()
        self.checker = CarChecker(cmap, params, self.config.margin)
        om = self.config.opening_margin  # checked by PlannerConfig
        self.opening_checker = CarChecker(cmap, params, om) if om is not None else None
        self._opening_start: tuple[float, float, float] | None = None
        """The start whose opening is held to ``opening_margin`` in the current ``plan`` (None: no constraint)."""
        k = 1.0 / self.config.turn_radius
        self._curvatures = (-k, -0.5 * k, 0.0, 0.5 * k, k)

    # ------------------------------------------------------------------ costs and checks
    def path_cost(
        self,
        prims: list[Primitive],
        prev_direction: int = 0,
        prev_curvature: float | None = None,
        flip: bool = False,
    ) -> float:
        """Length-based cost of a chain of primitives (no clearance term). ``flip``: the chain will be driven
        backwards (search from the goal), so its forward pieces are the ones driven in reverse."""
        c = self.config
        cost = 0.0
        d_prev, k_prev = prev_direction, prev_curvature
        rev_dir = 1 if flip else -1
        for p in prims:
            cost += p.length * (1.0 + (c.reverse_weight if p.direction == rev_dir else 0.0))
            if d_prev and p.direction != d_prev:
                cost += c.cusp_cost
            elif k_prev is not None and d_prev:
                cost += c.steer_change_cost * abs(p.curvature - k_prev) * c.turn_radius
            d_prev, k_prev = p.direction, p.curvature
        return cost

    def check_along(
        self, start: tuple[float, float, float], prims: list[Primitive]
    ) -> tuple[bool, np.ndarray, float]:
        """(collision-free, approximate clearance per sample, sample spacing) along a chain of primitives."""
        sp = sample_primitives(start, prims, self.config.check_step)
        poses = sp.poses()
        approx = self.checker.approx_clearance(poses)
        return self.checker.free(poses, approx), approx, self.config.check_step

    def clearance_cost(self, clearance: np.ndarray, step: float) -> float:
        """Cost of passing closer than ``soft_clearance`` to obstacles (clearance: lower bounds per sample)."""
        c = self.config
        return float(c.clearance_weight * np.maximum(0.0, c.soft_clearance - clearance).sum() * step)

    def pose_free(self, pose: tuple[float, float, float]) -> bool:
        return self.checker.free(np.array([pose], dtype=np.float64))

    def opening_clear(self, start: tuple[float, float, float], prims: list[Primitive]) -> bool:
        """Whether the first ``opening_length`` m of a path (primitives in driving order from ``start``) keep
        ``opening_margin`` from every obstacle. True when the planner has no opening margin."""
        if self.opening_checker is None:
            return True
        sp = sample_primitives(start, prims, self.config.check_step)
        poses = sp.poses()[sp.s <= self.config.opening_length]
        return bool(self.opening_checker.free(poses))

    def _opening_ok(self, prims: list[Primitive], from_goal: bool) -> bool:
        """``opening_clear`` for a whole candidate in search order (un-parking order when ``from_goal``), if the
        current plan holds its opening to the margin."""
        if self._opening_start is None:
            return True
        driving = reverse_primitives(prims) if from_goal else prims
        return self.opening_clear(self._opening_start, merge_primitives(driving))

    # ------------------------------------------------------------------ goal
    def _goal_options(
        self, goal: GoalSpec
    ) -> list[tuple[tuple[float, float, float], list[Primitive], float]]:
        """(pre-runway pose, runway primitives, bonus) for each runway whose straight is collision-free."""
        gx, gy, gyaw = goal.pose
        out = []
        for r in goal.runways:
            pre = (gx - r * math.cos(gyaw), gy - r * math.sin(gyaw), gyaw)
            prims = [Primitive(0.0, 1 if r > 0 else -1, abs(r))] if abs(r) > 1e-6 else []
            if prims:
                if not self.check_along(pre, prims)[0]:
                    continue
            elif not self.pose_free(pre):
                continue
            out.append((pre, prims, goal.runway_bonus * abs(r)))
        return out

    def shot(
        self,
        pose: tuple[float, float, float],
        options: list[tuple[tuple[float, float, float], list[Primitive], float]],
        prev_direction: int = 0,
        prev_curvature: float | None = None,
        cost_bound: float = math.inf,
        flip: bool = False,
        accept: Callable[[list[Primitive]], bool] | None = None,
    ) -> tuple[list[Primitive], float] | None:
        """Cheapest collision-free Reeds-Shepp + runway path from ``pose`` to the goal, or None. ``accept``: an
        extra test a collision-free word must pass (the opening margin of the whole candidate it completes)."""
        cands = []
        for pre, runway, bonus in options:
            for word in reeds_shepp_words(pose, pre, self.config.turn_radius):
                prims = merge_primitives(word + runway)
                cost = self.path_cost(prims, prev_direction, prev_curvature, flip) - bonus
                if cost < cost_bound:
                    cands.append((cost, prims))
        cands.sort(key=lambda t: t[0])
        for cost, prims in cands:
            ok, clear, step = self.check_along(pose, prims)
            if ok and (accept is None or accept(prims)):
                return prims, cost + self.clearance_cost(clear, step)
        return None

    def shuffle(
        self, rear: tuple[float, float, float], goal: tuple[float, float, float], first_direction: int
    ) -> SampledPath | None:
        """A straight out-and-back along the goal's axis that ends at ``goal``, for a final heading correction.

        Reeds-Shepp paths for a sub-degree heading error are centimetre arcs no car can drive; two straights of
        about a metre give the tracker's heading feedback room to settle instead. Tried with ``first_direction``
        first, then the other way, for decreasing lengths; None if none is collision-free.
        """
        gx, gy, gyaw = goal
        c, s = math.cos(gyaw), math.sin(gyaw)
        t = (rear[0] - gx) * c + (rear[1] - gy) * s  # where the car sits along the axis
        on_axis = (gx + t * c, gy + t * s, gyaw)
        for length in (1.2, 0.9, 0.6):
            for d1 in (first_direction, -first_direction):
                back = d1 * t + length  # length of the return leg that ends at the goal
                if back < 0.4:
                    continue
                prims = [Primitive(0.0, d1, length), Primitive(0.0, -d1, back)]
                if self.check_along(on_axis, prims)[0]:
                    return sample_primitives(on_axis, prims, step=0.05)
        return None

    # ------------------------------------------------------------------ search
    def _key(self, x: float, y: float, yaw: float) -> tuple[int, int, int]:
        c = self.config
        return (
            int(math.floor(x / c.xy_resolution)),
            int(math.floor(y / c.xy_resolution)),
            int(math.floor(wrap_angle(yaw) / c.yaw_resolution)),
        )

    def _heuristic(self, x: float, y: float, yaw: float, goal: tuple[float, float, float]) -> float:
        d = math.hypot(goal[0] - x, goal[1] - y)
        return max(d, 0.5 * self.config.turn_radius * abs(wrap_angle(goal[2] - yaw)))

    def plan(self, start: tuple[float, float, float], goal: GoalSpec) -> PlanResult:
        """Plan from a rear-axle start pose (standing still, any gear) to ``goal``.

        The search grows from the goal first (it plans the way OUT of the slot and reverses it): the tight part of
        a manoeuvre is next to the slot, where a tree rooted there branches most. If that fails it searches from
        the start.
        """
        t0 = time.perf_counter()
        start_pose = np.array([start], dtype=np.float64)
        # The opening margin binds only where the start itself keeps it (a car parked tight beside a planter
        # could otherwise never leave); then every candidate path's first metres are held to it.
        self._opening_start = (
            start if self.opening_checker is not None and self.opening_checker.free(start_pose) else None
        )
        options = self._goal_options(goal)
        if not options:
            return PlanResult(None, math.inf, 0, 0, time.perf_counter() - t0)
        order = {"reverse": (True,), "forward": (False,), "both": (True, False)}[self.config.search]
        total_exp = total_shots = 0
        for from_goal in order:
            res = self._search(start, options, from_goal, time.perf_counter())
            total_exp += res.expansions
            total_shots += res.shots
            if res.path is not None:
                res.expansions, res.shots = total_exp, total_shots
                res.time = time.perf_counter() - t0
                return res
        return PlanResult(None, math.inf, total_exp, total_shots, time.perf_counter() - t0)

    def _search(
        self,
        start: tuple[float, float, float],
        options: list[tuple[tuple[float, float, float], list[Primitive], float]],
        from_goal: bool,
        t0: float,
    ) -> PlanResult:
        """One hybrid A* run: from the start towards the goal options, or (``from_goal``) from the goal options
        (driving out of the slot) towards the start."""
        c = self.config
        # Node: (x, y, yaw, g, parent, primitive, direction, curvature); roots have parent -1 and carry their
        # prefix (the reversed runway when searching from the goal) in ``prefixes``.
        nodes: list[tuple[float, float, float, float, int, Primitive | None, int, float | None]] = []
        prefixes: dict[int, list[Primitive]] = {}
        if from_goal:
            target = start
            shot_options = [(start, [], 0.0)]
            for pre, runway, bonus in options:
                rev = reverse_primitives(runway)
                g0 = self.path_cost(rev, flip=True) - bonus
                d0 = rev[-1].direction if rev else 0
                prefixes[len(nodes)] = rev
                nodes.append((pre[0], pre[1], pre[2], g0, -1, None, d0, 0.0 if rev else None))
        else:
            target = options[0][0]
            shot_options = options
            prefixes[0] = []
            nodes.append((start[0], start[1], start[2], 0.0, -1, None, 0, None))
        open_heap = [
            (n[3] + c.heuristic_weight * self._heuristic(n[0], n[1], n[2], target), i)
            for i, n in enumerate(nodes)
        ]
        heapq.heapify(open_heap)
        closed: dict[tuple[int, int, int], float] = {}
        best: tuple[float, int, list[Primitive]] | None = None
        expansions = shots = since_best = 0
        step_samples = np.linspace(0.0, c.step_length, max(2, math.ceil(c.step_length / c.check_step)) + 1)[
            1:
        ]
        while open_heap:
            f, idx = heapq.heappop(open_heap)
            x, y, yaw, g, parent, _, d_prev, k_prev = nodes[idx]
            key = self._key(x, y, yaw)
            if parent >= 0 and key in closed and closed[key] <= g - 1e-9:
                continue
            closed[key] = g
            if best is not None:
                # f is weighted; the unweighted bound g + h still prunes nodes that cannot beat the best.
                if g + self._heuristic(x, y, yaw, target) >= best[0]:
                    continue
            expansions += 1
            scheduled = expansions <= c.shot_all_first or expansions % c.shot_every == 0
            if scheduled and math.hypot(target[0] - x, target[1] - y) < c.shot_distance:
                shots += 1
                bound = best[0] - g if best is not None else math.inf
                accept = None
                if self._opening_start is not None:
                    # The branch to this node is walked only for a collision-free word (most shots have none).
                    def accept(tail: list[Primitive], idx: int = idx) -> bool:
                        return self._opening_ok(
                            self._chain_primitives(nodes, prefixes, idx) + tail, from_goal
                        )

                res = self.shot(
                    (x, y, yaw), shot_options, d_prev, k_prev, bound, flip=from_goal, accept=accept
                )
                if res is not None:
                    prims, cost = res
                    if best is None or g + cost < best[0]:
                        best = (g + cost, idx, prims)
                        since_best = 0
            if best is not None:
                since_best += 1
                if since_best > c.extra_expansions:
                    break
            if expansions >= c.max_expansions or (
                c.time_limit is not None and time.perf_counter() - t0 > c.time_limit
            ):
                break
            self._expand(idx, nodes, open_heap, closed, step_samples, target, from_goal)
        elapsed = time.perf_counter() - t0
        if best is None:
            return PlanResult(None, math.inf, expansions, shots, elapsed)
        total, idx, tail = best
        chain_idx = [idx]
        while nodes[chain_idx[-1]][4] >= 0:
            chain_idx.append(nodes[chain_idx[-1]][4])
        chain_idx.reverse()  # root first
        steps = [nodes[n][5] for n in chain_idx[1:]]
        prims = self._shortcut(start, nodes, chain_idx, prefixes[chain_idx[0]], steps, tail, from_goal)
        if from_goal:
            prims = reverse_primitives(prims)
        prims = merge_primitives(prims)
        path = sample_primitives(start, prims, step=0.05)
        return PlanResult(path, total, expansions, shots, elapsed, prims)

    @staticmethod
    def _chain_primitives(nodes, prefixes, idx: int) -> list[Primitive]:
        """The primitives from the tree's root (its prefix first) to node ``idx``, in search order."""
        steps = []
        while nodes[idx][4] >= 0:
            steps.append(nodes[idx][5])
            idx = nodes[idx][4]
        return prefixes[idx] + steps[::-1]

    def _shortcut(self, start, nodes, chain_idx, prefix, steps, tail, from_goal: bool, tries: int = 12):
        """Replace the tree part of a solution by one Reeds-Shepp word where that is cheaper and collision-free.

        The search tree's 1 m arcs weave; a direct word from the start to a later tree node (or, searching from
        the goal, from an early tree node to the start) often drives the same manoeuvre in fewer, longer pieces.
        Returns the primitives in search order (un-parking order when ``from_goal``).
        """
        best = prefix + steps + tail
        best_cost = self.path_cost(merge_primitives(best), flip=from_goal)
        n = len(chain_idx)
        if from_goal:
            # Un-parking order: root ... node k, then a direct word from node k to the start.
            for k in list(range(n - 1))[:tries]:
                node = nodes[chain_idx[k]]
                head = prefix + steps[:k]
                d_prev, k_prev = (head[-1].direction, head[-1].curvature) if head else (0, None)
                res = self.shot((node[0], node[1], node[2]), [(start, [], 0.0)], d_prev, k_prev, flip=True)
                if res is None:
                    continue
                cand = head + res[0]
                cost = self.path_cost(merge_primitives(cand), flip=True)
                if cost < best_cost - 0.1 and self._opening_ok(cand, from_goal):
                    return cand
            return best
        # Driving order: a direct word from the start to node k, then the rest of the tree and the shot.
        for k in list(range(n - 1, 0, -1))[:tries]:
            node = nodes[chain_idx[k]]
            res = self.shot(start, [((node[0], node[1], node[2]), [], 0.0)])
            if res is None:
                continue
            cand = res[0] + steps[k:] + tail
            cost = self.path_cost(merge_primitives(cand))
            if cost < best_cost - 0.1 and self._opening_ok(cand, from_goal):
                return cand
        return best

    def _expand(self, idx, nodes, open_heap, closed, step_samples, target, flip: bool) -> None:
        c = self.config
        x, y, yaw, g, _, _, d_prev, k_prev = nodes[idx]
        n = len(step_samples)
        # All children at once: (10 children, n samples) poses, one clearance lookup.
        ks = np.repeat(np.array(self._curvatures), 2)
        ds = np.tile(np.array([1.0, -1.0]), len(self._curvatures))
        u = ds[:, None] * step_samples[None, :]
        yaw_c = yaw + ks[:, None] * u
        straight = np.abs(ks) < 1e-9
        safe_k = np.where(straight, 1.0, ks)[:, None]
        xc = np.where(straight[:, None], x + u * math.cos(yaw), x + (np.sin(yaw_c) - math.sin(yaw)) / safe_k)
        yc = np.where(straight[:, None], y + u * math.sin(yaw), y - (np.cos(yaw_c) - math.cos(yaw)) / safe_k)
        poses = np.stack([xc, yc, yaw_c], axis=-1)
        clear = self.checker.approx_clearance(poses.reshape(-1, 3)).reshape(len(ks), n)
        free = self.checker.free_groups(poses, clear)
        for j in range(len(ks)):
            if not free[j]:
                continue
            prim = Primitive(float(ks[j]), int(ds[j]), c.step_length)
            g2 = (
                g
                + self.path_cost([prim], d_prev, k_prev, flip)
                + self.clearance_cost(clear[j], c.step_length / n)
            )
            nx, ny, nyaw = float(xc[j, -1]), float(yc[j, -1]), float(wrap_angle(yaw_c[j, -1]))
            key = self._key(nx, ny, nyaw)
            if key in closed and closed[key] <= g2:
                continue
            nodes.append((nx, ny, nyaw, g2, idx, prim, int(ds[j]), float(ks[j])))
            h = self._heuristic(nx, ny, nyaw, target)
            heapq.heappush(open_heap, (g2 + c.heuristic_weight * h, len(nodes) - 1))


def reverse_primitives(prims: list[Primitive]) -> list[Primitive]:
    """The same path driven backwards: pieces in reverse order, each in the opposite gear (same curvature)."""
    return [Primitive(p.curvature, -p.direction, p.length) for p in reversed(prims)]
