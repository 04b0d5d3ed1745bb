"""World layout: the two parking scenes, their slots, parked cars, static obstacles, markings and start poses.

``make_scene`` is a pure function of its options and a numpy ``Generator``: the same seed gives the same scene.

Perpendicular lot (like CARLA Town04-Opt): 4 rows x 16 slots = 64 slots, two aisles along x and two cross aisles at
the ends, walls all around. Rows 1 and 2 stand back to back between the aisles. Slot ``r * 16 + c`` is row ``r``,
column ``c``. The goal heading of a perpendicular slot points out of the slot into its aisle (reverse-in parking);
success accepts either heading.

Parallel street (like CARLA Town10HD-Opt): 6 slots along the kerb (y = 0) of a straight street, a sidewalk behind the
kerb, a planter closing each end of the parking lane and a kerb on the far side of the road. The goal heading is +x,
the direction of travel in the near lane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .vehicle import VehicleParams

SCENARIOS: tuple[str, ...] = ("perpendicular", "parallel")
SLOT_SPLITS: tuple[str, ...] = ("train", "eval", "all")
LANE_END_SIDES: tuple[str, ...] = ("any", "ahead", "behind")
"""Which end of the street a drawn lane-end planter closes (``LayoutOptions.par_lane_end_side``)."""

KIND_VEHICLE = "vehicle"
KIND_OBSTACLE = "obstacle"


@dataclass(frozen=True)
class Box:
    """An extruded oriented rectangle: a parked car, a wall, a kerb or a planter."""

    x: float
    y: float
    yaw: float
    length: float
    width: float
    height: float
    color: tuple[int, int, int]
    kind: str


@dataclass(frozen=True)
class Slot:
    """A parking slot. ``yaw`` is the goal heading of a car parked in it; ``length`` runs along that heading."""

    index: int
    x: float
    y: float
    yaw: float
    length: float
    width: float


@dataclass(frozen=True)
class Walkway:
    """A straight stretch pedestrians can walk along: from ``start`` to ``end`` (world x, y)."""

    start: tuple[float, float]
    end: tuple[float, float]


@dataclass
class Scene:
    """Everything static in one episode's world."""

    scenario: str
    bounds: tuple[float, float, float, float]
    """(x_min, y_min, x_max, y_max) of the map; leaving it ends the episode."""
    slots: list[Slot]
    target: Slot
    boxes: list[Box]
    lines: list[tuple[tuple[float, float], tuple[float, float]]]
    """Painted white lines on the ground: (start, end) world points."""
    line_width: float
    aisle_axes: list[tuple[float, float, float, float]]
    """Drivable lanes as (x_min, x_max, y_centre, half_width); the ego starts on one of them."""
    crossings: list[Walkway] = field(default_factory=list)
    """Candidate pedestrian paths across the driving lanes."""
    alongs: list[Walkway] = field(default_factory=list)
    """Candidate pedestrian paths along the driving lanes or sidewalks."""


@dataclass(frozen=True)
class LayoutOptions:
    """Options of the scene generator (all distances in metres)."""

    scenario: str = "perpendicular"
    slot_split: str = "all"
    """Which target slots may be drawn: ``train`` (even indices), ``eval`` (odd) or ``all``."""
    occupancy: tuple[float, float] = (0.3, 0.9)
    """Range of the share of non-target slots that hold a parked car (drawn per episode)."""
    perp_slot_width: float = 2.9
    perp_slot_length: float = 5.5
    perp_aisle_width: float = 6.5
    perp_rows: int = 4
    perp_cols: int = 16
    par_slot_length: float = 6.5
    par_slot_width: float = 2.5
    par_num_slots: int = 6
    par_road_width: float = 6.0
    """Drivable width between the parking lane and the far kerb."""
    par_lane_end_prob: float = 0.0
    """Street only: probability that a planter closes the parking lane right beside the target slot, ahead of it or
    behind it (a fair coin; covering the slots between the target and that end of the street).
    A training-time randomisation: with the even/odd split no training slot has the street's end planter directly
    ahead, which only the held-out slot 5 has (``docs/benchmark.md``, session 4). 0 = the fixed street (the
    protocol's world); the draws are made only when it is above 0, so the fixed street's seeds are unchanged."""
    par_lane_end_side: str = "any"
    """Street only, with ``par_lane_end_prob`` > 0: which end a drawn planter closes, ``ahead`` (from the target's
    front edge on: the held-out slot 5's geometry), ``behind`` (up to its rear edge) or ``any`` (the fair coin).
    The coin is drawn whatever this is, so the rest of a seed's scene is the same for every value."""

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise ValueError(f"Unknown scenario {self.scenario!r}; expected one of {SCENARIOS}.")
        if self.slot_split not in SLOT_SPLITS:
            raise ValueError(f"Unknown slot_split {self.slot_split!r}; expected one of {SLOT_SPLITS}.")
        lo, hi = self.occupancy
        if not (0.0 <= lo <= hi <= 1.0):
            raise ValueError(f"occupancy must satisfy 0 <= low <= high <= 1, got {self.occupancy}.")
        if not (0.0 <= self.par_lane_end_prob <= 1.0):
            raise ValueError(f"par_lane_end_prob must be in [0, 1], got {self.par_lane_end_prob}.")
        if self.par_lane_end_side not in LANE_END_SIDES:
            raise ValueError(
                f"Unknown par_lane_end_side {self.par_lane_end_side!r}; expected one of {LANE_END_SIDES}."
            )
        if self.perp_rows != 4 and self.scenario == "perpendicular":
            raise ValueError("The perpendicular lot has exactly 4 rows (two double-sided aisles).")

    @property
    def num_slots(self) -> int:
        return self.perp_rows * self.perp_cols if self.scenario == "perpendicular" else self.par_num_slots


def split_slots(num_slots: int, split: str) -> list[int]:
    """Indices of the target slots of a split: E2E Parking trains on even slots and evaluates on odd ones."""
    if split == "train":
        return list(range(0, num_slots, 2))
    if split == "eval":
        return list(range(1, num_slots, 2))
    if split == "all":
        return list(range(num_slots))
    raise ValueError(f"Unknown slot_split {split!r}; expected one of {SLOT_SPLITS}.")


_CAR_COLOURS: tuple[tuple[int, int, int], ...] = (
    (200, 30, 30),
    (30, 60, 180),
    (230, 230, 230),
    (40, 40, 40),
    (150, 150, 160),
    (20, 120, 60),
    (220, 180, 30),
    (120, 70, 40),
    (90, 30, 120),
    (60, 150, 200),
)
WALL_COLOUR = (150, 140, 130)
KERB_COLOUR = (175, 175, 165)
PLANTER_COLOUR = (70, 120, 50)
PAR_MARGIN = 15.0
"""Length of street (m) before the first and after the last kerbside slot, closed by a planter at the kerb."""


def _wall(x0: float, y0: float, x1: float, y1: float, height: float = 2.0, colour=WALL_COLOUR) -> Box:
    """Axis-aligned box spanning [x0, x1] x [y0, y1]."""
    return Box((x0 + x1) / 2, (y0 + y1) / 2, 0.0, x1 - x0, y1 - y0, height, colour, KIND_OBSTACLE)


def _planter(x0: float, x1: float, lane_width: float) -> Box:
    """A low planter closing the kerbside parking lane over [x0, x1]."""
    return _wall(x0, 0.0, x1, lane_width, height=0.6, colour=PLANTER_COLOUR)


def _parked_car(slot: Slot, rng: np.random.Generator, along_margin: float) -> Box:
    """A parked car of random size and colour, roughly centred in ``slot``, either heading."""
    length = float(rng.uniform(4.2, 4.9))
    width = float(rng.uniform(1.7, 1.95))
    height = float(rng.uniform(1.4, 1.7))
    slack_long = max(0.0, (slot.length - length) / 2 - along_margin)
    slack_lat = max(0.0, (slot.width - width) / 2 - 0.25)
    d_long = float(rng.uniform(-slack_long, slack_long))
    d_lat = float(rng.uniform(-slack_lat, slack_lat))
    c, s = math.cos(slot.yaw), math.sin(slot.yaw)
    x = slot.x + d_long * c - d_lat * s
    y = slot.y + d_long * s + d_lat * c
    yaw = slot.yaw + float(rng.uniform(-0.03, 0.03)) + (math.pi if rng.random() < 0.5 else 0.0)
    colour = _CAR_COLOURS[int(rng.integers(len(_CAR_COLOURS)))]
    return Box(x, y, yaw, length, width, height, colour, KIND_VEHICLE)


def _perpendicular(opts: LayoutOptions) -> tuple[list[Slot], list[Box], list, tuple, list, list, list]:
    w, d, a = opts.perp_slot_width, opts.perp_slot_length, opts.perp_aisle_width
    cols = opts.perp_cols
    end_aisle = a
    x_lo, x_hi = end_aisle, end_aisle + cols * w
    width_x = x_hi + end_aisle
    # Rows along y: row0 [0, d], aisle A [d, d+a], rows 1-2 [d+a, 3d+a], aisle B [3d+a, 3d+2a], row3 [3d+2a, 4d+2a].
    row_y = [(0.0, d), (d + a, 2 * d + a), (2 * d + a, 3 * d + a), (3 * d + 2 * a, 4 * d + 2 * a)]
    row_yaw = [math.pi / 2, -math.pi / 2, math.pi / 2, -math.pi / 2]  # out of the slot, into its aisle
    height_y = 4 * d + 2 * a
    slots = []
    for r, (y0, y1) in enumerate(row_y):
        for c in range(cols):
            slots.append(Slot(r * cols + c, x_lo + (c + 0.5) * w, (y0 + y1) / 2, row_yaw[r], d, w))
    t = 0.3
    boxes = [
        _wall(-t, -t, width_x + t, 0.0),
        _wall(-t, height_y, width_x + t, height_y + t),
        _wall(-t, 0.0, 0.0, height_y),
        _wall(width_x, 0.0, width_x + t, height_y),
    ]
    lines = []
    for y0, y1 in row_y:
        for c in range(cols + 1):
            x = x_lo + c * w
            lines.append(((x, y0), (x, y1)))
    lines.append(((x_lo, row_y[1][1]), (x_hi, row_y[1][1])))  # between the back-to-back rows
    aisles = [(0.0, width_x, d + a / 2, a / 2), (0.0, width_x, 3 * d + 1.5 * a, a / 2)]
    crossings, alongs = [], []
    for _, _, yc, hw in aisles:
        alongs.append(Walkway((0.8, yc + hw - 0.7), (width_x - 0.8, yc + hw - 0.7)))
        alongs.append(Walkway((0.8, yc - hw + 0.7), (width_x - 0.8, yc - hw + 0.7)))
        for c in range(cols + 1):
            x = x_lo + c * w
            crossings.append(Walkway((x, yc - hw + 0.35), (x, yc + hw - 0.35)))
    return slots, boxes, lines, (0.0, 0.0, width_x, height_y), aisles, crossings, alongs


def _parallel(opts: LayoutOptions) -> tuple[list[Slot], list[Box], list, tuple, list, list, list]:
    ln, sw, n, road = opts.par_slot_length, opts.par_slot_width, opts.par_num_slots, opts.par_road_width
    x_lo, x_hi = PAR_MARGIN, PAR_MARGIN + n * ln
    length_x = x_hi + PAR_MARGIN
    sidewalk = 3.0
    slots = [Slot(i, x_lo + (i + 0.5) * ln, sw / 2, 0.0, ln, sw) for i in range(n)]
    y_far = sw + road
    boxes = [
        _wall(0.0, -sidewalk - 0.3, length_x, -sidewalk, height=3.0),  # building line behind the sidewalk
        _wall(0.0, -0.15, length_x, 0.0, height=0.15, colour=KERB_COLOUR),  # kerb
        _planter(0.0, x_lo, sw),  # planters close the parking lane
        _planter(x_hi, length_x, sw),
        _wall(0.0, y_far, length_x, y_far + 0.3, height=0.15, colour=KERB_COLOUR),  # far kerb
    ]
    lines = _parallel_lines(opts, 0, n - 1)
    aisles = [(0.0, length_x, sw + road / 4, road / 4)]
    alongs = [Walkway((0.5, -sidewalk / 2), (length_x - 0.5, -sidewalk / 2))]
    crossings = [Walkway((x, sw + 0.35), (x, y_far - 0.35)) for x in np.linspace(x_lo - 4, x_hi + 4, 12)]
    return slots, boxes, lines, (0.0, -sidewalk - 0.3, length_x, y_far + 0.3), aisles, crossings, alongs


def _parallel_lines(opts: LayoutOptions, first: int, last: int) -> list:
    """The street's painted lines with the parking lane open from slot ``first`` to slot ``last`` (inclusive)."""
    ln, sw, road = opts.par_slot_length, opts.par_slot_width, opts.par_road_width
    x_lo = PAR_MARGIN
    length_x = 2 * PAR_MARGIN + opts.par_num_slots * ln
    lines = [((x_lo + first * ln, sw), (x_lo + (last + 1) * ln, sw))]
    for i in range(first, last + 2):
        x = x_lo + i * ln
        lines.append(((x, 0.0), (x, sw)))
    lines.append(((0.0, sw + road / 2), (length_x, sw + road / 2)))  # centre line
    return lines


def _close_lane_ends(
    opts: LayoutOptions, slots: list[Slot], target: int, rng: np.random.Generator
) -> tuple[list[Box], list, set[int]]:
    """Draw whether a planter closes the parking lane right ahead of or behind the target slot (one side at most:
    a slot closed at both ends is a gap of exactly one slot length, tighter than anything in the protocol, where
    the expert's planner sometimes finds no path).

    Returns the extra planter boxes, the painted lines of the lane that stays open and the slot indices the planter
    covers (they get no parked car). Always makes two draws, whatever the target, so the rest of the scene's draws
    do not depend on the outcome.
    """
    n = len(slots)
    close = rng.random() < opts.par_lane_end_prob
    ahead = rng.random() < 0.5
    if opts.par_lane_end_side != "any":
        ahead = opts.par_lane_end_side == "ahead"
    first, last = 0, n - 1
    ln, sw = opts.par_slot_length, opts.par_slot_width
    boxes = []
    if close and ahead and target < n - 1:  # from the target's front edge to the street-end planter
        boxes.append(_planter(slots[target].x + ln / 2, slots[n - 1].x + ln / 2, sw))
        last = target
    elif close and not ahead and target > 0:  # from the street-start planter to the target's rear edge
        boxes.append(_planter(slots[0].x - ln / 2, slots[target].x - ln / 2, sw))
        first = target
    covered = set(range(0, first)) | set(range(last + 1, n))
    return boxes, _parallel_lines(opts, first, last), covered


def make_scene(opts: LayoutOptions, rng: np.random.Generator, target_index: int | None = None) -> Scene:
    """Generate one scene: draw the target slot (from the split unless given) and fill the other slots.

    Raises:
        ValueError: if ``target_index`` is out of range or not in the configured split.
    """
    if opts.scenario == "perpendicular":
        slots, boxes, lines, bounds, aisles, crossings, alongs = _perpendicular(opts)
        along_margin = 0.3
    else:
        slots, boxes, lines, bounds, aisles, crossings, alongs = _parallel(opts)
        along_margin = 0.5
    allowed = split_slots(len(slots), opts.slot_split)
    if target_index is None:
        target_index = int(allowed[int(rng.integers(len(allowed)))])
    elif target_index not in allowed:
        raise ValueError(
            f"target slot {target_index} is not in split {opts.slot_split!r} "
            f"({len(allowed)} slots: {allowed[:4]}...)."
        )
    target = slots[target_index]
    covered: set[int] = set()
    if opts.scenario == "parallel" and opts.par_lane_end_prob > 0:
        planters, lines, covered = _close_lane_ends(opts, slots, target_index, rng)
        boxes.extend(planters)
    share = float(rng.uniform(*opts.occupancy))
    for slot in slots:
        fill = rng.random() < share
        if slot.index != target_index and fill and slot.index not in covered:
            boxes.append(_parked_car(slot, rng, along_margin))
    lw = 0.15
    return Scene(opts.scenario, bounds, slots, target, boxes, lines, lw, aisles, crossings, alongs)


START_SIDES = ("any", "ahead", "behind")
"""Where the target slot may lie along the start heading: ``ahead`` (the car drives towards it), ``behind`` (the car
has driven past it) or ``any`` (the world's own mixture)."""
START_DISTANCE: tuple[float, float] = (4.0, 10.0)
"""The world's band of start distances to the slot centre, m."""


def check_start_options(distance_range: tuple[float, float], side: str) -> tuple[float, float]:
    """Validate the start options (``ParkingEnv``'s ``start_distance`` and ``start_side``, the recorder's settings).

    Returns:
        The distance range as a (low, high) tuple of floats.
    """
    lo, hi = (float(v) for v in distance_range)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo <= hi):
        raise ValueError(f"start_distance must be 0 <= low <= high (m), got {distance_range}")
    if side not in START_SIDES:
        raise ValueError(f"start_side must be one of {START_SIDES}, got {side!r}")
    return lo, hi


def sample_start(
    scene: Scene,
    rng: np.random.Generator,
    params: VehicleParams,
    distance_range: tuple[float, float] = START_DISTANCE,
    side: str = "any",
) -> tuple[float, float, float]:
    """Draw a lane-aligned start pose (x, y, yaw) on the aisle next to the target slot.

    The ego's centre lies ``distance_range`` metres from the slot centre; its heading is along the aisle, either
    direction for the perpendicular lot and +x (traffic direction) on the street. On the lot the slot is ahead of
    the car or behind it with equal odds, on the street ahead 30 % of the time.

    ``side`` (``START_SIDES``) forces the slot ahead of or behind the car, a training-time option for oversampling
    one kind of start. The same random numbers are drawn whatever ``side`` is (the parked cars, drawn before, are
    the same for a seed); the lot keeps the drawn end of the aisle and turns the car where needed, the street keeps
    the drawn distance and puts the car on the asked side of the slot.
    """
    if side not in START_SIDES:
        raise ValueError(f"Unknown start side {side!r}; expected one of {START_SIDES}.")
    target = scene.target
    # The aisle whose centre line is nearest to the slot's mouth.
    aisle = min(scene.aisle_axes, key=lambda a: abs(a[2] - target.y))
    x_min, x_max, yc, half = aisle
    lateral = yc - target.y
    margin = params.length / 2 + 1.0
    for _ in range(100):
        dist = float(rng.uniform(*distance_range))
        if abs(lateral) >= dist:
            dist = abs(lateral) + 0.5
        dx = math.sqrt(dist**2 - lateral**2)
        if scene.scenario == "parallel":
            # Pull up beside or past the slot, as a driver does before reversing in.
            dx = dx if rng.random() < 0.7 else -dx
            yaw = 0.0
            if side != "any":
                dx = abs(dx) if side == "behind" else -abs(dx)
        else:
            dx = dx if rng.random() < 0.5 else -dx
            yaw = 0.0 if rng.random() < 0.5 else math.pi
            if side != "any":
                # Heading +x has the slot ahead when the car is short of it (dx < 0), heading -x when dx > 0.
                towards = 0.0 if dx < 0 else math.pi
                yaw = towards if side == "ahead" else math.pi - towards
        x = target.x + dx
        if x_min + margin <= x <= x_max - margin:
            return x, yc, yaw
    raise RuntimeError("Could not place a start pose inside the aisle; the layout options are inconsistent.")
