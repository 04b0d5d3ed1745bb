"""A test-time pedestrian guard on the policy's controls: the expert's own arc test (session 38, not the paper).

ParkFormer learns when to wait for a pedestrian from the expert's labels; the expert decides with a geometric test
(:class:`gym_parking.expert.controller.PedestrianGuard`). With that test run on the car's own arc (the arc at the
current road-wheel angle, in the gear the control asks for, ``YieldConfig.path="arc"``) the expert still parks
without collisions (``docs/benchmark.md``, session 37), and everything the arc test reads is in the policy's inputs
(speed, wheel angle, the pedestrian history) or in its output (the gear). ``pedestrian_guard="arc"`` runs the same
test on every control the policy selects and replaces the pedal by a full brake where it finds a walker on the arc
and the car would move.

It is a rule on top of the network, which the paper does not have: a row beside ParkFormer, never ParkFormer
itself. It is stateless (no hysteresis, unlike the expert's two clear steps), so the same observation and decoded
action always give the same guarded action.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import Tensor

from gym_parking.expert.controller import PedestrianGuard, YieldConfig, arc_path, arc_poses
from gym_parking.expert.geometry import centre_to_rear
from gym_parking.vehicle import VehicleParams

FULL_BRAKE = -1.0
"""The pedal the guard commands (the env's full brake, the lowest throttle_brake bin)."""
GUARD_REACTION_S = 0.1
"""One control step at the env's 10 Hz: the time a car drives on before the guard's next test can brake it."""


def arc_hazards(
    pedestrians: np.ndarray,
    speed: np.ndarray,
    wheel_angle: np.ndarray,
    reverse: np.ndarray,
    params: VehicleParams | None = None,
    config: YieldConfig | None = None,
    lookahead: np.ndarray | None = None,
) -> np.ndarray:
    """Whether the expert's arc test finds a pedestrian on each car's arc -> (B,) bool.

    Args:
        pedestrians: (B, K, H, 7) the env's pedestrian history (``observation.pedestrians``), ego frame, metres.
        speed: (B,) signed speed, m/s. wheel_angle: (B,) road-wheel angle, rad.
        reverse: (B,) bool, the gear the control asks for.
        params: the car (the env's default car when None). config: the test's horizon, lookahead and margin
            (the expert's defaults when None).
        lookahead: (B,) metres of arc checked for each car, in place of ``config.lookahead`` (None: that one).
    """
    params = params or VehicleParams()
    guard = PedestrianGuard(params, config)
    if lookahead is None:
        lengths = np.full(len(speed), guard.cfg.lookahead)
    else:
        lengths = np.asarray(lookahead, dtype=float)
        if lengths.shape != (len(speed),) or not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
            raise ValueError(
                f"arc_hazards: lookahead must be ({len(speed)},) finite metres > 0, got {lengths.tolist()}"
            )
    # The pedestrian history is in the frame of the ego centre, so the centre is the origin here.
    centre = (0.0, 0.0, 0.0)
    rear = centre_to_rear(*centre, params.rear_axle_offset)
    out = np.zeros(len(speed), dtype=bool)
    for b in range(len(speed)):
        swept, times = arc_path(
            rear,
            float(speed[b]),
            float(wheel_angle[b]),
            bool(reverse[b]),
            params.wheelbase,
            float(lengths[b]),
        )
        out[b] = guard.hazard(pedestrians[b], centre, swept, times)
    return out


def guard_actions(
    actions: Tensor,
    pedestrians: Tensor,
    speed: Tensor,
    wheel_angle: Tensor,
    params: VehicleParams | None = None,
    config: YieldConfig | None = None,
    lookahead: np.ndarray | None = None,
) -> tuple[Tensor, Tensor]:
    """Full brake where the arc test finds a pedestrian and the car would move.

    Args:
        actions: (B, 3) decoded controls in env units [throttle_brake, steer, reverse].
        pedestrians: (B, K, H, 7) raw pedestrian history. speed, wheel_angle: (B,) raw state (m/s, rad).
        lookahead: (B,) metres of arc checked for each car (None: ``config.lookahead``, the expert's 6 m).
    Returns:
        (guarded actions (B, 3), held (B,) bool: the rows whose pedal the guard replaced).
    """
    if actions.ndim != 2 or actions.shape[1] != 3:
        raise ValueError(f"pedestrian guard: actions must be (B, 3), got {tuple(actions.shape)}")
    params = params or VehicleParams()
    reverse = actions[:, 2] > 0.5
    hazard = arc_hazards(
        pedestrians.detach().cpu().double().numpy(),
        speed.detach().cpu().double().numpy(),
        wheel_angle.detach().cpu().double().numpy(),
        reverse.cpu().numpy(),
        params,
        config,
        lookahead,
    )
    # The car would move: a pedal above full brake (coasting rolls on too), or it is still rolling.
    would_move = (actions[:, 0] > FULL_BRAKE + 1e-6) | (speed.abs() >= params.standstill_speed)
    held = torch.from_numpy(hazard).to(actions.device) & would_move
    guarded = actions.clone()
    guarded[held, 0] = FULL_BRAKE
    return guarded, held


def guard_lookaheads(
    speed: np.ndarray, base_m: float, params: VehicleParams | None = None, config: YieldConfig | None = None
) -> np.ndarray:
    """``pedestrian_guard_lookahead_m``: (B,) metres of arc the pedestrian guard checks for cars at ``speed`` (B,)
    m/s: ``base_m`` plus the car's stopping length (:func:`stopping_lengths` over one control step,
    :data:`GUARD_REACTION_S`), at most the expert's look-ahead (``config.lookahead``, 6 m). A standing car checks
    ``base_m`` only: it covers a few centimetres in its next step, and the test runs again on every step."""
    if not math.isfinite(base_m) or base_m <= 0:
        raise ValueError(f"guard_lookaheads: base_m must be finite and > 0, got {base_m}")
    cap = (config or YieldConfig()).lookahead
    return np.minimum(base_m + stopping_lengths(speed, GUARD_REACTION_S, 0.0, params), cap)


def arc_blocked(
    occupied: np.ndarray,
    cell_x: np.ndarray,
    cell_y: np.ndarray,
    wheel_angle: np.ndarray,
    reverse: np.ndarray,
    length: float | np.ndarray,
    margin: float,
    params: VehicleParams | None = None,
    step: float = 0.25,
) -> np.ndarray:
    """Whether each car's outline, swept along its arc past where it stands, covers an occupied BEV cell -> (B,) bool.

    The check ``pedestrian_guard_pullaway_check_m`` puts on a forced pull-away (session 41): the resume drives the
    car with the network's throttle, and the walker test alone lets it drive into a parked neighbour.

    Args:
        occupied: (B, rows, cols) bool, the cells to keep clear of (the BEV's vehicle and obstacle channels), in the
            ego-centre frame of ``cell_x`` (rows,) / ``cell_y`` (cols,), the cells' centres in metres.
        wheel_angle: (B,) road-wheel angle, rad. reverse: (B,) bool, the gear of the pulled action.
        length: metres of arc checked, past the pose the car stands at (which is not checked: a car parked close
            to a neighbour may still pull away from it); one for every car, or (B,) one each (the obstacle brake's
            stopping distances). margin: how far, m, the outline is inflated.
        params: the car (the env's default car when None). step: spacing of the checked poses along the arc, m.
    """
    if occupied.ndim != 3 or occupied.shape[1:] != (len(cell_x), len(cell_y)):
        raise ValueError(
            f"arc_blocked: occupied must be (B, {len(cell_x)}, {len(cell_y)}), got {tuple(occupied.shape)}"
        )
    lengths = np.broadcast_to(np.asarray(length, dtype=float), (len(wheel_angle),))
    params = params or VehicleParams()
    rear_x = -(params.length / 2.0 - params.rear_axle_offset)  # the body's rear edge in the rear-axle frame
    front_x = rear_x + params.length
    half_w = params.width / 2.0 + margin
    rear = centre_to_rear(0.0, 0.0, 0.0, params.rear_axle_offset)
    corner = np.hypot(max(abs(rear_x), front_x) + margin, half_w)
    out = np.zeros(len(wheel_angle), dtype=bool)
    for b in range(len(wheel_angle)):
        rows, cols = np.nonzero(occupied[b])
        pts = np.stack([cell_x[rows], cell_y[cols]], axis=-1)
        # Only cells a swept outline can reach: the rear axle moves at most `length` from where it stands, and the
        # inflated outline reaches at most its far corner's distance from the rear axle.
        pts = pts[np.hypot(pts[:, 0], pts[:, 1]) <= abs(rear[0]) + lengths[b] + corner]
        if len(pts) == 0:
            continue
        curvature = np.tan(float(wheel_angle[b])) / params.wheelbase
        # (N, 3) rear-axle poses past the one the car stands at.
        poses = arc_poses(rear, -1 if reverse[b] else 1, curvature, float(lengths[b]), step)[1:]
        if len(poses) == 0:  # an arc shorter than one step
            continue
        # The cells in each pose's rear-axle frame (N, P, 2).
        dx = pts[None, :, 0] - poses[:, None, 0]
        dy = pts[None, :, 1] - poses[:, None, 1]
        c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        inside = (lx >= rear_x - margin) & (lx <= front_x + margin) & (np.abs(ly) <= half_w)
        out[b] = bool(inside.any())
    return out


def stopping_lengths(
    speed: np.ndarray,
    reaction_s: float,
    extra_m: float,
    params: VehicleParams | None = None,
    throttle: np.ndarray | None = None,
) -> np.ndarray:
    """(B,) metres a car at ``speed`` (B,) m/s covers before it stands if it starts a full brake ``reaction_s``
    from now, plus ``extra_m``: |v| t + v^2 / (2 max_brake) + extra. The obstacle brake's look-ahead: the brake
    acts within the step it is commanded in, and ``reaction_s`` covers a step that passes before the test sees the
    hazard (the raster's cells are 0.31 m apart).

    With ``throttle`` (B,) in [0, 1], the pedal that pushes each car along its motion over those ``reaction_s``
    (0 where it coasts or brakes), the car speeds up to v1 = |v| + throttle max_accel t first: (|v| + v1) / 2 t +
    v1^2 / (2 max_brake) + extra, never shorter than without it."""
    params = params or VehicleParams()
    v = np.abs(np.asarray(speed, dtype=float))
    v1 = v
    if throttle is not None:
        push = np.clip(np.asarray(throttle, dtype=float), 0.0, 1.0)
        if push.shape != v.shape:
            raise ValueError(f"throttle must have the speed's shape {v.shape}, got {push.shape}")
        v1 = v + push * params.max_accel * reaction_s
    return (v + v1) / 2.0 * reaction_s + v1 * v1 / (2.0 * params.max_brake) + extra_m
