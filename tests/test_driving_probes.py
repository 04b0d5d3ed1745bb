"""The counts of bench/steer_lag.py and bench/first_action.py on hand-made runs and controls."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_SPEC = importlib.util.spec_from_file_location(
    "steer_lag", Path(__file__).resolve().parents[1] / "bench" / "steer_lag.py"
)
steer_lag = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(steer_lag)


def _controls(steers: list[float]) -> np.ndarray:
    out = np.zeros((len(steers), 3))
    out[:, 0] = 0.3
    out[:, 1] = steers
    return out


def test_a_kept_steer_that_follows_late_is_counted_with_its_lag() -> None:
    # The expert turns the wheel from right lock to left lock at step 2; the policy keeps right lock for three
    # steps, then follows at step 5 (lag 3).
    label = _controls([-0.93, -0.93, 0.9, 0.9, 0.9, 0.9, 0.9])
    action = _controls([-0.93, -0.93, -0.93, -0.93, -0.93, 0.9, 0.9])
    s = steer_lag.steer_lock_stats(label, action)
    # One change (step 2; steps 3 and 4 lag behind it, they are no new change); step 5 follows it.
    assert s["changes"] == 1
    assert s["kept"] == 1
    assert s["followed"] == 1
    assert s["lags"] == [3]
    assert s["steer_agree"] == 4
    assert s["steps"] == 7


def test_a_policy_that_follows_at_once_has_no_kept_change() -> None:
    # Two jumps of the expert's wheel (steps 2 and 4), both followed on the same step.
    label = _controls([0.0, 0.0, 0.8, 0.8, -0.8])
    s = steer_lag.steer_lock_stats(label, label.copy())
    assert s["changes"] == 2
    assert s["kept"] == 0
    assert s["lags"] == [0, 0]


def test_a_change_never_followed_within_the_window_is_not_followed() -> None:
    label = _controls([0.0] + [1.0] * 20)
    action = _controls([0.0] * 21)
    s = steer_lag.steer_lock_stats(label, action, window=10)
    assert s["changes"] == 1
    assert s["kept"] == 1
    assert s["followed"] == 0
    merged = steer_lag.merge([s, steer_lag.steer_lock_stats(label, label.copy())])
    assert merged["changes"] == 2
    assert merged["followed"] == 1


def test_steer_lock_stats_rejects_mismatched_shapes() -> None:
    with pytest.raises(ValueError, match="same shape"):
        steer_lag.steer_lock_stats(np.zeros((3, 3)), np.zeros((2, 3)))


_FA_SPEC = importlib.util.spec_from_file_location(
    "first_action", Path(__file__).resolve().parents[1] / "bench" / "first_action.py"
)
first_action = importlib.util.module_from_spec(_FA_SPEC)
_FA_SPEC.loader.exec_module(first_action)


def test_first_actions_agree_on_gear_and_steer_not_on_the_pedal() -> None:
    expert = np.array([0.3, -0.92, 1.0])
    assert first_action.first_actions_agree(expert, np.array([1.0, -0.93, 1.0]))
    # Same steer, other gear: the policy would drive forward where the expert reverses.
    assert not first_action.first_actions_agree(expert, np.array([0.3, -0.93, 0.0]))
    # Same gear, the wheel turned the other way (slot 5's far-ahead starts).
    assert not first_action.first_actions_agree(np.array([0.3, 0.92, 1.0]), np.array([0.3, -0.93, 1.0]))
    with pytest.raises(ValueError, match="shape"):
        first_action.first_actions_agree(np.zeros(2), np.zeros(3))
