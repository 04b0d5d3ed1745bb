"""The fixed closed-loop evaluation protocol: which runs, from which start poses, with which seeds.

In the style of E2E Parking (CARLA Town04: 16 held-out slots x 6 start poses x 4 repetitions = 384 runs).

**Perpendicular** (64-slot lot, rows ``r`` = 0..3 of 16 columns, slot ``16 r + c``). The held-out ``eval`` split is the
32 odd slots (odd columns 1, 3, ..., 15 of every row); training uses the even ones. We take 16 of the 32, four per
row, alternating the columns so that every odd column is used twice: rows 0 and 2 use columns 1, 5, 9, 13; rows 1 and
3 use columns 3, 7, 11, 15. Slots: 1 5 9 13 19 23 27 31 33 37 41 45 51 55 59 63.

Start poses (6 per slot): the ego is on the centre line of the slot's aisle (6.0 m from the slot centre across the
aisle), heading along the aisle in either direction, at a signed offset ``s`` along its heading from the slot:
``s`` = -4 m (the slot is 4 m ahead), +3 m and +7 m (the ego has driven past it, as before reversing in). Pose ``k``
has heading ``+x`` for even ``k`` and ``-x`` for odd ``k`` and offset ``OFFSETS[k // 2]``. The centre distances
(7.2, 6.7, 9.2 m) lie in the world's 4-10 m start band. Where a pose would leave the aisle's drivable stretch (the
car's half length + 1 m from the end walls, as ``layout.sample_start``), x is clamped onto it (slots next to the end
walls: 63's +7 m pose going +x becomes +4.6 m).

**Parallel** (6 kerbside slots). With 6 slots, E2E Parking's even/odd split leaves 3 held-out slots (1, 3, 5). The
default ``parallel_slots="eval"`` keeps the evaluation held out: 3 slots x 16 start poses x 8 repetitions = 384 runs.
``parallel_slots="all"`` runs every slot (6 x 16 x 4 = 384; slots 0, 2, 4 are then training slots and the per-slot
table says so). Start poses: in the near lane's centre, heading +x (traffic direction), at offsets
``s`` = -7, -6, -5, -4, -3 m (the slot is ahead) and +3.0, +3.6, ..., +9.0 m (past it, 11 values): 31 % before the
slot, as the world's sampler (30 %). Centre distances 4.1-9.4 m.

**Repetitions** change only the seed: parked cars (occupancy, sizes, colours, positions) and pedestrians.

**Seeds**: ``seed = base + 1000 * slot + 10 * start_pose_index + repetition`` with base 1,000,000 (perpendicular) or
2,000,000 (parallel); far from the small seeds the dataset recorder uses. Every run passes
``reset(seed=seed, options={"target_slot": slot, "start_pose": (x, y, yaw)})``.

**Quick** (48 runs a scenario): the repetition-0 runs, every ``n/48``-th start pose, shifted by one per slot so both
headings occur (perpendicular: 16 slots x 3 poses; parallel eval: 3 x 16).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass

import numpy as np

from gym_parking.layout import LayoutOptions, Scene, make_scene, split_slots
from gym_parking.vehicle import VehicleParams

SCENARIOS = ("perpendicular", "parallel")
GYM_TASKS = {"perpendicular": "Perpendicular-v0", "parallel": "Parallel-v0"}
SEED_BASE = {"perpendicular": 1_000_000, "parallel": 2_000_000}
PERP_OFFSETS = (-4.0, 3.0, 7.0)
"""Signed offsets along the heading from the slot (m): negative = slot ahead, positive = driven past it."""
PAR_OFFSETS = (-7.0, -6.0, -5.0, -4.0, -3.0) + tuple(round(3.0 + 0.6 * i, 2) for i in range(11))
FULL_RUNS = 384
QUICK_RUNS = 48
TIMEOUT_S = 30.0


@dataclass(frozen=True)
class Run:
    """One closed-loop run of the protocol."""

    scenario: str
    target_slot: int
    start_pose_index: int
    repetition: int
    seed: int
    start_pose: tuple[float, float, float]
    """(x, y, yaw) of the ego centre, world frame."""

    def reset_options(self) -> dict:
        return {"target_slot": self.target_slot, "start_pose": self.start_pose}


def perpendicular_slots() -> list[int]:
    """The 16 held-out perpendicular slots (see the module docstring)."""
    opts = LayoutOptions(scenario="perpendicular")
    cols = opts.perp_cols
    eval_slots = set(split_slots(opts.num_slots, "eval"))
    out = []
    for r in range(opts.perp_rows):
        columns = (1, 5, 9, 13) if r % 2 == 0 else (3, 7, 11, 15)
        out.extend(r * cols + c for c in columns)
    assert all(s in eval_slots for s in out)
    return out


def parallel_slots(which: str = "eval") -> list[int]:
    opts = LayoutOptions(scenario="parallel")
    if which not in ("eval", "all"):
        raise ValueError(f"parallel_slots must be 'eval' or 'all', got {which!r}.")
    return split_slots(opts.num_slots, which)


def _static_scene(scenario: str, slot: int) -> Scene:
    # The slot and aisle geometry do not depend on the rng (only the parked cars do).
    return make_scene(LayoutOptions(scenario=scenario), np.random.default_rng(0), slot)


def start_pose(
    scenario: str, slot: int, index: int, params: VehicleParams | None = None
) -> tuple[float, float, float]:
    """The deterministic start pose ``index`` for ``slot`` (ego centre, world frame)."""
    params = params or VehicleParams()
    scene = _static_scene(scenario, slot)
    target = scene.target
    aisle = min(scene.aisle_axes, key=lambda a: abs(a[2] - target.y))
    x_min, x_max, yc, _ = aisle
    margin = params.length / 2 + 1.0
    if scenario == "perpendicular":
        if not 0 <= index < 2 * len(PERP_OFFSETS):
            raise IndexError(f"perpendicular start pose index {index} out of range 0..5")
        yaw = 0.0 if index % 2 == 0 else math.pi
        s = PERP_OFFSETS[index // 2]
    else:
        if not 0 <= index < len(PAR_OFFSETS):
            raise IndexError(f"parallel start pose index {index} out of range 0..{len(PAR_OFFSETS) - 1}")
        yaw = 0.0
        s = PAR_OFFSETS[index]
    x = target.x + s * math.cos(yaw)
    x = min(max(x, x_min + margin), x_max - margin)
    return (round(float(x), 6), round(float(yc), 6), yaw)


def make_runs(scenario: str, quick: bool = False, parallel_which: str = "eval") -> list[Run]:
    """The protocol's run list for one scenario, in a fixed order (slot, start pose, repetition)."""
    if scenario == "perpendicular":
        slots, n_poses = perpendicular_slots(), 2 * len(PERP_OFFSETS)
    elif scenario == "parallel":
        slots, n_poses = parallel_slots(parallel_which), len(PAR_OFFSETS)
    else:
        raise ValueError(f"Unknown scenario {scenario!r}; expected one of {SCENARIOS}.")
    n_reps = FULL_RUNS // (len(slots) * n_poses)
    assert len(slots) * n_poses * n_reps == FULL_RUNS, (scenario, len(slots), n_poses)
    runs = []
    for slot in slots:
        for k in range(n_poses):
            pose = start_pose(scenario, slot, k)
            for rep in range(n_reps):
                seed = SEED_BASE[scenario] + 1000 * slot + 10 * k + rep
                runs.append(Run(scenario, slot, k, rep, seed, pose))
    if quick:
        stride = len(slots) * n_poses // QUICK_RUNS
        runs = [
            r
            for r in runs
            if r.repetition == 0 and (r.start_pose_index + slots.index(r.target_slot)) % stride == 0
        ]
        assert len(runs) == QUICK_RUNS, len(runs)
    return runs


def runs_digest(runs: list[Run]) -> str:
    """sha256 of the run list (scenario, slot, pose index, repetition, seed, start pose): the protocol's identity."""
    payload = json.dumps([asdict(r) for r in runs], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(payload.encode()).hexdigest()


def describe(scenario: str, quick: bool = False, parallel_which: str = "eval") -> dict:
    """A JSON-able summary of a scenario's protocol (for the table's metadata)."""
    runs = make_runs(scenario, quick, parallel_which)
    return {
        "scenario": scenario,
        "quick": quick,
        "n_runs": len(runs),
        "slots": sorted({r.target_slot for r in runs}),
        "n_start_poses": len({r.start_pose_index for r in runs}),
        "n_repetitions": len({r.repetition for r in runs}),
        "timeout_s": TIMEOUT_S,
        "pedestrians": True,
        "digest": runs_digest(runs),
        "seeds": [r.seed for r in runs],
    }
