"""What a recording is made of: its settings, the quality filter, and the deterministic episode -> seed plan.

Everything that decides the content of the dataset lives in :class:`RecordSettings`; its :meth:`fingerprint` is kept
in the shard manifest so that an interrupted run only resumes with the very settings it was started with.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from importlib import metadata
from typing import Any

from gym_parking.features import IMAGE_SIZE, MAX_PEDESTRIANS
from gym_parking.layout import LANE_END_SIDES, START_DISTANCE, check_start_options
from gym_parking.pedestrians import PedestrianTraffic

DEFAULT_REPO_ID = "lerobot_parkformer/parking_expert"
SCENARIOS: tuple[str, ...] = ("perpendicular", "parallel")
PAPER_EPISODES = 272
"""The paper's dataset size (both scenarios together)."""
FPS = 10
"""Control (and recording) rate, Hz."""
ROBOT_TYPE = "gym_parking_car"
RETRY_SEED_STRIDE = 1_000_000
"""Attempt ``a`` of episode slot ``i`` uses seed ``base_seed + i + a * RETRY_SEED_STRIDE``: a rejected seed is
replaced by a fresh one that no other slot uses, independent of the number of workers and of interruptions."""
FORMAT_VERSION = 1
"""Version of the layout of our extra metadata files (meta/parking_*.json)."""


_LATER_FIELDS: dict[str, Any] = {
    "lane_end_prob": 0.0,
    "lane_end_side": "any",
    "start_distance": list(START_DISTANCE),
    "start_side": "any",
    "expert_opening_margin": None,
    "dagger_replan_moving": False,
    "expert_yield_path": "plan",
    "expert_obstacle_slow": None,
    "min_pedestrians": PedestrianTraffic.min_count,
    "pedestrian_start_window_s": PedestrianTraffic.start_window_s,
    "pedestrian_crossing_share": PedestrianTraffic.crossing_share,
}
"""Settings added after the first recordings, with the defaults at which ``to_dict`` leaves them out."""


def generator_version() -> str:
    """Version string of the code that generated a dataset (the distribution's version)."""
    try:
        return metadata.version("lerobot_policy_parkformer")
    except metadata.PackageNotFoundError:
        return "unknown"


@dataclass(frozen=True)
class QualityFilter:
    """The paper's filter: keep an episode only when it succeeded with a small final error."""

    max_position_error: float = 0.5
    """Largest final centre distance to the slot, m (strictly below is kept)."""
    max_orientation_error_deg: float = 0.5
    """Largest final heading error, degrees (strictly below is kept)."""
    require_success: bool = True
    """Keep only episodes that ended with the env's success (stopped in the slot for the hold time)."""

    def rejection_reason(
        self, termination: str | None, position_error: float, orientation_error: float
    ) -> str | None:
        """Why an episode with this outcome is rejected, or None when it is kept."""
        if self.require_success and termination != "success":
            return f"termination={termination or 'none'}"
        if not position_error < self.max_position_error:
            return f"position_error={position_error:.3f}m>={self.max_position_error}m"
        if not orientation_error < self.max_orientation_error_deg:
            return f"orientation_error={orientation_error:.3f}deg>={self.max_orientation_error_deg}deg"
        return None


NOISE_CORRELATION = 0.8
"""Step-to-step correlation of the recording's action noise (about 0.5 s of drift at 10 Hz)."""


@dataclass(frozen=True)
class RecordSettings:
    """Everything that determines the recorded content (not where it is written or how many workers write it)."""

    episodes: int = PAPER_EPISODES
    scenarios: tuple[str, ...] = SCENARIOS
    seed: int = 0
    image_size: tuple[int, int] = IMAGE_SIZE
    max_pedestrians: int = MAX_PEDESTRIANS
    slot_split: str = "train"
    """Target slots the expert parks in: E2E Parking's even slots (``train``); the odd ones stay for evaluation."""
    depth: bool = False
    bev: bool = False
    cameras: bool = True
    """Record the four cameras (False: a camera-free dataset of state, goal, pedestrians and the GT BEV, for
    ``perception=bev_gt``; it records in seconds instead of minutes and trains without video decoding)."""
    action_noise: float = 0.0
    """DART-style exploration: the env executes the driver's control plus temporally correlated Gaussian noise
    (AR(1), correlation :data:`NOISE_CORRELATION` per step, this std in units of full pedal / full lock) while the
    frame records the driver's clean control, so the data shows how the expert recovers from the drift a learned
    policy makes. No noise is added while the driver brakes fully (standstill holds stay holds)."""
    max_steps: int | None = None
    """Cut episodes after this many steps (None: the env's own 30 s timeout)."""
    max_attempts: int = 50
    """Seeds tried per episode slot before the run gives up on the quality filter."""
    quality: QualityFilter = field(default_factory=QualityFilter)
    driver: str = "expert"
    """Name of the driver (``expert`` for the real command, ``dagger`` for policy-driven episodes labelled by the
    expert; tests use their own scripted drivers)."""
    dagger_policy: str | None = None
    """With ``driver="dagger"``: the policy checkpoint (``pretrained_model`` folder) that drives."""
    dagger_expert_share: float = 0.0
    """With ``driver="dagger"``: probability per step that the env executes the expert's label instead."""
    dagger_stall_takeover_s: float | None = None
    """With ``driver="dagger"``: the expert takes over for ``dagger_takeover_steps`` once the car has stood this
    long while the expert would pull away (``lerobot_parkformer.dagger``); None: off."""
    dagger_takeover_steps: int = 10
    """Length of a stall takeover, steps."""
    dagger_replan_moving: bool = False
    """With ``driver="dagger"``: the labelling expert re-plans on the move when the car leaves its tracker's
    deviation limits or rolls against its plan's gear (``ExpertConfig.replan_while_moving``) instead of labelling
    full brakes until it stands."""
    lane_end_prob: float = 0.0
    """Street only: probability that a planter closes the parking lane right beside the target slot, ahead of it or
    behind it (a fair coin; ``LayoutOptions.par_lane_end_prob``), so that training slots also see a lane end
    directly ahead or behind."""
    lane_end_side: str = "any"
    """Which end such a planter closes: ``any`` (the fair coin), ``ahead`` (from the target's front edge on, the
    held-out slot 5's geometry) or ``behind`` (``LayoutOptions.par_lane_end_side``)."""
    start_distance: tuple[float, float] = START_DISTANCE
    """Range of the start pose's distance to the slot centre, m (``ParkingEnv.start_distance``; default the
    world's 4-10 m band). A training-time option, like ``start_side``, for oversampling one kind of start."""
    start_side: str = "any"
    """Where the target slot lies along the start heading: ``any`` (the world's mixture), ``ahead`` or ``behind``
    (``layout.START_SIDES``)."""
    min_pedestrians: int = PedestrianTraffic.min_count
    """Fewest pedestrians an episode draws (``gym_parking.pedestrians.PedestrianTraffic``; the world's default 0).
    With ``pedestrian_start_window_s`` and ``pedestrian_crossing_share`` a training-time option for recording more
    encounters with walkers; the benchmark's world keeps the defaults."""
    pedestrian_start_window_s: float = PedestrianTraffic.start_window_s
    """Pedestrians set off at a time uniform on ``[0, this]`` s (the world's default 12)."""
    pedestrian_crossing_share: float = PedestrianTraffic.crossing_share
    """Share of pedestrians that cross the lane between the start and the slot (the world's default 0.6)."""
    expert_opening_margin: float | None = None
    """Street only: the expert (driving, or labelling a DAgger run) plans each path's first metres with this hard
    clearance to parked cars and kerb first (``gym_parking.expert.with_opening_margin``), m; None: its usual
    margins."""
    expert_yield_path: str = "plan"
    """Whose swept path the expert's pedestrian guard checks, driving or labelling (``YieldConfig.path``): ``plan``
    (its planned path: the labels of every set before session 37), ``arc`` (the car's own arc at its road-wheel
    angle in the gear it asks for: waits that follow what the policy sees) or ``plan_or_arc``."""
    expert_obstacle_slow: float | None = None
    """The expert driver's speed limit near obstacles, m/s (``ExpertConfig.obstacle_slow_speed``, with its
    look-ahead, margin and goal radius at their defaults); None: no limit (every set before session 53)."""

    def __post_init__(self) -> None:
        if self.episodes < 1:
            raise ValueError(f"episodes must be >= 1, got {self.episodes}")
        if not self.scenarios or len(set(self.scenarios)) != len(self.scenarios):
            raise ValueError(f"scenarios must be a non-empty list without repeats, got {self.scenarios}")
        for s in self.scenarios:
            if s not in SCENARIOS:
                raise ValueError(f"Unknown scenario {s!r}; expected one of {SCENARIOS}")
        h, w = self.image_size
        if h <= 0 or w <= 0:
            raise ValueError(f"image_size must be positive, got {self.image_size}")
        if self.max_attempts < 1:
            raise ValueError(f"max_attempts must be >= 1, got {self.max_attempts}")
        if not self.cameras and (self.depth or not self.bev):
            raise ValueError(
                "a camera-free recording needs bev=True and depth=False (depth targets are per camera)"
            )
        if not (0.0 <= self.action_noise <= 1.0) or not math.isfinite(self.action_noise):
            raise ValueError(f"action_noise must be in [0, 1], got {self.action_noise}")
        if (self.driver == "dagger") != (self.dagger_policy is not None):
            raise ValueError("driver='dagger' and dagger_policy (the checkpoint that drives) go together")
        if not (0.0 <= self.lane_end_prob <= 1.0):
            raise ValueError(f"lane_end_prob must be in [0, 1], got {self.lane_end_prob}")
        if self.lane_end_side not in LANE_END_SIDES:
            raise ValueError(f"lane_end_side must be one of {LANE_END_SIDES}, got {self.lane_end_side!r}")
        if self.lane_end_side != "any" and self.lane_end_prob == 0.0:
            raise ValueError("lane_end_side needs lane_end_prob > 0 (no planter is drawn otherwise)")
        check_start_options(self.start_distance, self.start_side)
        self.pedestrian_traffic().check(self.max_pedestrians)
        m = self.expert_opening_margin
        if m is not None and not (math.isfinite(m) and m > 0):
            raise ValueError(f"expert_opening_margin must be a positive number of metres, got {m}")
        v = self.expert_obstacle_slow
        if v is not None and (not (math.isfinite(v) and v > 0) or self.driver != "expert"):
            raise ValueError(
                f"expert_obstacle_slow must be a positive speed, m/s, with the expert driver; got {v} with "
                f"driver {self.driver!r}"
            )
        from gym_parking.expert.controller import YIELD_PATHS

        if self.expert_yield_path not in YIELD_PATHS:
            raise ValueError(
                f"expert_yield_path must be one of {YIELD_PATHS}, got {self.expert_yield_path!r}"
            )
        if not (0.0 <= self.dagger_expert_share <= 1.0):
            raise ValueError(f"dagger_expert_share must be in [0, 1], got {self.dagger_expert_share}")
        if self.dagger_stall_takeover_s is not None and (
            self.driver != "dagger"
            or not (math.isfinite(self.dagger_stall_takeover_s) and self.dagger_stall_takeover_s > 0)
        ):
            raise ValueError(
                "dagger_stall_takeover_s needs the dagger driver and a positive number of seconds, got "
                f"{self.dagger_stall_takeover_s}"
            )
        if self.dagger_replan_moving and self.driver != "dagger":
            raise ValueError("dagger_replan_moving needs the dagger driver (--dagger CHECKPOINT)")
        if self.dagger_takeover_steps < 1:
            raise ValueError(f"dagger_takeover_steps must be >= 1, got {self.dagger_takeover_steps}")
        if self.max_steps is not None and self.max_steps < 2:
            raise ValueError(
                f"max_steps must be >= 2 (LeRobot needs 2 frames for stats), got {self.max_steps}"
            )

    def pedestrian_traffic(self) -> PedestrianTraffic:
        """The env's pedestrian-traffic option these settings record with."""
        return PedestrianTraffic(
            min_count=self.min_pedestrians,
            start_window_s=self.pedestrian_start_window_s,
            crossing_share=self.pedestrian_crossing_share,
        )

    def episodes_per_scenario(self) -> dict[str, int]:
        """The total split as evenly as possible across scenarios (earlier scenarios get the remainder)."""
        n, k = divmod(self.episodes, len(self.scenarios))
        return {s: n + (1 if i < k else 0) for i, s in enumerate(self.scenarios)}

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (tuples become lists). The settings added after the first recordings
        (``_LATER_FIELDS``: the lane end, start options, opening margin, re-planning labels, pedestrian traffic)
        are left out at their defaults so that the
        fingerprints of recordings made before they existed stay valid (an interrupted one still resumes)."""
        data = json.loads(json.dumps(asdict(self)))
        for key, default in _LATER_FIELDS.items():
            if data[key] == default:
                del data[key]
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RecordSettings:
        """Inverse of :meth:`to_dict`."""
        data = dict(data)
        data["scenarios"] = tuple(data["scenarios"])
        data["image_size"] = tuple(data["image_size"])
        data["quality"] = QualityFilter(**data["quality"])
        if "start_distance" in data:
            data["start_distance"] = tuple(data["start_distance"])
        return cls(**data)

    def fingerprint(self) -> str:
        """Short stable hash of the settings."""
        blob = json.dumps(self.to_dict(), sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


@dataclass(frozen=True)
class EpisodeSlot:
    """One episode of the dataset to be: its final position, scenario and first seed."""

    index: int
    """Episode index in the final dataset."""
    scenario: str

    def seed(self, base_seed: int, attempt: int) -> int:
        """Seed of attempt ``attempt`` (0 = first try) of this slot."""
        return base_seed + self.index + attempt * RETRY_SEED_STRIDE


def plan_slots(settings: RecordSettings) -> list[EpisodeSlot]:
    """All episode slots in dataset order: the scenarios one after the other."""
    slots: list[EpisodeSlot] = []
    for scenario, n in settings.episodes_per_scenario().items():
        start = len(slots)
        slots.extend(EpisodeSlot(start + i, scenario) for i in range(n))
    return slots


def default_segment_episodes(episodes: int, workers: int) -> int:
    """Episodes per segment: about 4 segments per worker, at most 40 episodes each (34 for the paper's 272 on 2).

    A segment is the unit of resume (an interrupted run loses at most the segments being written, about 1.5 minutes
    of work each at the paper's size) and of merging (LeRobot's aggregation costs about 2 s per source dataset), so
    its size trades lost work against merge time.
    """
    per_worker = math.ceil(episodes / max(1, workers))
    return max(1, min(40, math.ceil(per_worker / 4)))
