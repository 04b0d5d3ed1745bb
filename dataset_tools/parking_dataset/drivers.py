"""Which driver records the episodes: the expert by default, or any importable factory named ``module:attr``.

The driver is named by a string (not passed as an object) so that worker processes, started with ``spawn``, can
build their own and so that the name can go into the dataset's metadata.
"""

from __future__ import annotations

import importlib

from .episode import Driver

EXPERT = "expert"


class ExpertUnavailableError(RuntimeError):
    """The expert package (``gym_parking.expert.ParkingExpert``) cannot be imported."""


def make_driver(name: str) -> Driver:
    """Build the driver called ``name``: ``expert`` or ``package.module:callable`` (a class or factory)."""
    if name == EXPERT:
        try:
            from gym_parking.expert import ParkingExpert
        except ImportError as err:
            raise ExpertUnavailableError(
                "The parking expert is not available: `from gym_parking.expert import ParkingExpert` failed "
                f"({err}). The recorder needs it to drive the episodes."
            ) from err
        # The recorder snaps every control itself; asking the expert to snap too keeps its internal state (what
        # it believes it commanded) equal to what the env executes.
        try:
            return ParkingExpert(snap=True)
        except TypeError:
            return ParkingExpert()
    module_name, sep, attr = name.partition(":")
    if not sep or not module_name or not attr:
        raise ValueError(f"Driver must be 'expert' or 'module:callable', got {name!r}")
    factory = getattr(importlib.import_module(module_name), attr)
    return factory()
