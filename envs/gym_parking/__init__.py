"""gym_parking: a pymunk parking world with surround-view cameras and moving pedestrians (gymnasium env).

Importing the package registers ``gym_parking/Perpendicular-v0`` and ``gym_parking/Parallel-v0`` (the registration
must happen at import so LeRobot's async vector envs, which start workers with forkserver, find the ids).
"""

from gymnasium.envs.registration import register, registry

from .env import ParkingEnv, SuccessTolerance, slot_errors

__all__ = ["ParkingEnv", "SuccessTolerance", "slot_errors", "GYM_IDS", "MAX_EPISODE_STEPS"]

MAX_EPISODE_STEPS = 300
"""30 s at the 10 Hz control rate, E2E Parking's timeout."""

GYM_IDS = {"perpendicular": "gym_parking/Perpendicular-v0", "parallel": "gym_parking/Parallel-v0"}

for _scenario, _gym_id in GYM_IDS.items():
    if _gym_id not in registry:
        register(
            id=_gym_id,
            entry_point="gym_parking.env:ParkingEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs={"scenario": _scenario},
        )
