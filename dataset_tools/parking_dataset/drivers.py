"""Which driver records the episodes: the expert by default, or any importable factory named ``module:attr``.

The driver is named by a string (not passed as an object) so that worker processes, started with ``spawn``, can
build their own and so that the name can go into the dataset's metadata.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from gym_parking.action_bins import DEFAULT_ACTION_BINS

from .episode import Driver

if TYPE_CHECKING:
    from .settings import RecordSettings

EXPERT = "expert"
DAGGER = "dagger"


class ExpertUnavailableError(RuntimeError):
    """The expert (``gym_parking.expert.expert.ParkingExpert``) cannot be imported."""


def make_driver(
    name: str,
    policy_path: str | None = None,
    expert_share: float = 0.0,
    stall_takeover_s: float | None = None,
    takeover_steps: int = 10,
    expert_opening_margin: float | None = None,
    replan_while_moving: bool = False,
    yield_path: str = "plan",
    obstacle_slow: float | None = None,
) -> Driver:
    """Build the driver called ``name``: ``expert``, ``dagger`` (``policy_path`` drives, the expert labels; see
    ``lerobot_parkformer.dagger``) or ``package.module:callable`` (a class or factory). ``expert_opening_margin``:
    the expert's street plans hold their opening to this clearance (``gym_parking.expert.with_opening_margin``).
    ``replan_while_moving``: dagger only, the labelling expert re-plans on the move (``ExpertConfig``).
    ``yield_path``: whose swept path the expert's pedestrian guard checks (``YieldConfig.path``).
    ``obstacle_slow``: expert only, its speed limit near obstacles, m/s (``ExpertConfig.obstacle_slow_speed``)."""
    if expert_opening_margin is not None and name not in (DAGGER, EXPERT):
        raise ValueError(f"expert_opening_margin applies to the expert and dagger drivers, not {name!r}")
    if replan_while_moving and name != DAGGER:
        raise ValueError(f"replan_while_moving applies to the dagger driver, not {name!r}")
    if yield_path != "plan" and name not in (DAGGER, EXPERT):
        raise ValueError(f"yield_path applies to the expert and dagger drivers, not {name!r}")
    if obstacle_slow is not None and name != EXPERT:
        raise ValueError(f"obstacle_slow applies to the expert driver, not {name!r}")
    if name == DAGGER:
        if policy_path is None:
            raise ValueError("The dagger driver needs the policy checkpoint that drives (--dagger PATH)")
        from lerobot_parkformer.dagger import DaggerDriver

        return DaggerDriver(
            policy_path,
            expert_share,
            stall_takeover_s=stall_takeover_s,
            takeover_steps=takeover_steps,
            expert_opening_margin=expert_opening_margin,
            replan_while_moving=replan_while_moving,
            yield_path=yield_path,
        )
    if name == EXPERT:
        try:
            from gym_parking.expert.controller import YieldConfig
            from gym_parking.expert.expert import ExpertConfig, ParkingExpert, with_opening_margin
        except ImportError as err:
            raise ExpertUnavailableError(
                "The parking expert is not available: `from gym_parking.expert.expert import ParkingExpert` failed "
                f"({err}). The recorder needs it to drive the episodes."
            ) from err
        # The expert snaps its own control to the dataset's bins, so what it believes it commanded is what the env
        # executes (the recorder snaps again, which leaves a snapped value unchanged).
        config = ExpertConfig(yielding=YieldConfig(path=yield_path), obstacle_slow_speed=obstacle_slow or 0.0)
        if expert_opening_margin is not None:
            config = with_opening_margin(config, expert_opening_margin)
        return ParkingExpert(config, snap=DEFAULT_ACTION_BINS)
    module_name, sep, attr = name.partition(":")
    if not sep or not module_name or not attr:
        raise ValueError(f"Driver must be 'expert' or 'module:callable', got {name!r}")
    factory = getattr(importlib.import_module(module_name), attr)
    return factory()


def driver_for(settings: RecordSettings) -> Driver:
    """The driver a recording's settings name, built with every driver option they carry. The recorder's workers,
    its up-front check and the benchmarks that re-drive a recording all build it here, so none drops an option."""
    return make_driver(
        settings.driver,
        settings.dagger_policy,
        settings.dagger_expert_share,
        settings.dagger_stall_takeover_s,
        settings.dagger_takeover_steps,
        settings.expert_opening_margin,
        settings.dagger_replan_moving,
        settings.expert_yield_path,
        settings.expert_obstacle_slow,
    )
