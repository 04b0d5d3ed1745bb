"""LeRobot env type ``parking``: ``lerobot-eval --env.type=parking --env.task=Perpendicular-v0`` builds the world.

LeRobot derives the gym id from the type: package ``gym_parking``, id ``gym_parking/<task>``; the tasks are
``Perpendicular-v0`` and ``Parallel-v0``. ``preprocess_observation`` maps the env's ``pixels`` dict to
``observation.images.<camera>``, ``agent_pos`` to ``observation.state`` and every other array key (``goal``,
``pedestrians``, ``bev``, ``depth``) to ``observation.<key>``; ``features``/``features_map`` below say the same for
LeRobot's policy-feature bookkeeping.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig
from lerobot.utils.constants import ACTION, OBS_IMAGES, OBS_STATE

from gym_parking.features import (
    BEV_GT_SPEC,
    MAX_PEDESTRIANS,
    OBS_BEV,
    OBS_GOAL,
    OBS_PEDESTRIANS,
    PED_FEATURES,
    PED_HISTORY,
)
from gym_parking.rig import BEV_CLASSES, CAMERA_NAMES, BevSpec

TASKS = {"Perpendicular-v0": "perpendicular", "Parallel-v0": "parallel"}


@EnvConfig.register_subclass("parking")
@dataclass
class ParkingEnvConfig(EnvConfig):
    """The parking world as a LeRobot env. Fields mirror ``gym_parking.ParkingEnv``'s options."""

    task: str | None = "Perpendicular-v0"
    """``Perpendicular-v0`` (64-slot lot) or ``Parallel-v0`` (6 kerbside slots)."""
    fps: int = 10
    episode_length: int = 300
    """Steps before truncation (30 s at 10 Hz)."""
    image_size: int = 128
    """Height and width of each camera image."""
    max_pedestrians: int = MAX_PEDESTRIANS
    pedestrian_history: int = PED_HISTORY
    slot_split: str = "eval"
    """Target slots drawn at reset: ``eval`` (odd slots, held out from training), ``train`` (even) or ``all``."""
    bev: bool = False
    """Also return the ground-truth BEV raster (needed by a policy trained with ``perception=bev_gt``)."""
    bev_range: float = BEV_GT_SPEC.x_max
    """Half extent (m) of the BEV raster; with ``bev_resolution`` the recorder's grid by default
    (``gym_parking.features.BEV_GT_SPEC``: 64 x 64 over [-10, 10] m), so a policy trained on a recorded dataset gets
    the raster it was trained on."""
    bev_resolution: float = BEV_GT_SPEC.resolution
    depth: bool = False
    render_mode: str = "rgb_array"
    render_size: int = 512
    render_cameras_in_view: bool = True
    """Tile the four cameras beside the top view in rendered videos."""
    features: dict[str, PolicyFeature] = field(default_factory=dict)
    features_map: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise ValueError(f"Unknown parking task {self.task!r}; expected one of {sorted(TASKS)}.")
        s = self.image_size
        self.features = {ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(3,))}
        self.features_map = {ACTION: ACTION, "agent_pos": OBS_STATE}
        for cam in CAMERA_NAMES:
            self.features[f"pixels/{cam}"] = PolicyFeature(type=FeatureType.VISUAL, shape=(s, s, 3))
            self.features_map[f"pixels/{cam}"] = f"{OBS_IMAGES}.{cam}"
        self.features["agent_pos"] = PolicyFeature(type=FeatureType.STATE, shape=(4,))
        self.features["goal"] = PolicyFeature(type=FeatureType.STATE, shape=(3,))
        self.features["pedestrians"] = PolicyFeature(
            type=FeatureType.STATE, shape=(self.max_pedestrians, self.pedestrian_history, PED_FEATURES)
        )
        self.features_map["goal"] = OBS_GOAL
        self.features_map["pedestrians"] = OBS_PEDESTRIANS
        if self.bev:
            grid = BevSpec(
                -self.bev_range, self.bev_range, -self.bev_range, self.bev_range, self.bev_resolution
            )
            self.features["bev"] = PolicyFeature(
                type=FeatureType.STATE, shape=(len(BEV_CLASSES), *grid.shape)
            )
            self.features_map["bev"] = OBS_BEV

    @property
    def gym_kwargs(self) -> dict:
        return {
            "image_size": self.image_size,
            "max_pedestrians": self.max_pedestrians,
            "pedestrian_history": self.pedestrian_history,
            "slot_split": self.slot_split,
            "bev": self.bev,
            "bev_range": self.bev_range,
            "bev_resolution": self.bev_resolution,
            "depth": self.depth,
            "render_mode": self.render_mode,
            "render_size": self.render_size,
            "render_cameras_in_view": self.render_cameras_in_view,
            "max_episode_steps": self.episode_length,
        }
