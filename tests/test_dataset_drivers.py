"""Scripted drivers for the dataset tests (importable by the recorder's worker processes as ``module:attr``).

They stand in for the expert so that the tests exercise the recorder, not the planner: short, deterministic
episodes that exercise throttle, steering and reverse.
"""

from __future__ import annotations

import os

import numpy as np

CRASH_ENV = "PARKING_TEST_CRASH_AFTER_ACTS"
"""If set, :class:`CrashingCreep` kills its process (``os._exit``) on that many ``act`` calls."""


class Creep:
    """Roll forward while steering, brake, then engage reverse: every action axis moves."""

    def reset(self, env) -> None:
        self.t = 0

    def act(self, obs) -> np.ndarray:
        self.t += 1
        if self.t <= 4:
            return np.array([0.35, 0.3, 0.0])
        if self.t <= 7:
            return np.array([-0.6, -0.2, 0.0])
        return np.array([0.2, 0.55, 1.0])


class CrashingCreep(Creep):
    """:class:`Creep` that dies mid-episode like a killed worker when ``PARKING_TEST_CRASH_AFTER_ACTS`` is set."""

    acts = 0

    def act(self, obs) -> np.ndarray:
        CrashingCreep.acts += 1
        limit = os.environ.get(CRASH_ENV)
        if limit is not None and CrashingCreep.acts >= int(limit):
            os._exit(17)
        return super().act(obs)


def test_creep_uses_every_axis() -> None:
    d = Creep()
    d.reset(None)
    acts = np.array([d.act(None) for _ in range(10)])
    assert (acts[:, 0] > 0).any() and (acts[:, 0] < 0).any()
    assert (acts[:, 2] == 1).any() and (acts[:, 2] == 0).any()
