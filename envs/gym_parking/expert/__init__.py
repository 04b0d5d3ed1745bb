"""The scripted expert driver: a Reeds-Shepp / hybrid A* planner and a path tracker that yields to pedestrians.

``ParkingExpert`` drives one ``ParkingEnv`` episode (``reset(env)`` plans, ``act(obs)`` returns the controls);
``run_expert_episodes`` runs a seed sweep and ``summarize`` turns it into SR/PE/OE/CR figures. The command
``parking-expert`` (``gym_parking.expert.cli``) prints them.
"""

from .expert import (
    EpisodeRecord,
    ExpertConfig,
    ParkingExpert,
    run_expert_episodes,
    summarize,
    with_opening_margin,
)

__all__ = [
    "EpisodeRecord",
    "ExpertConfig",
    "ParkingExpert",
    "run_expert_episodes",
    "summarize",
    "with_opening_margin",
]
