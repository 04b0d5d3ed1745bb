"""The frame count of bench/gear_labels.py on hand-made frames."""

import importlib.util
from pathlib import Path

import numpy as np

_SPEC = importlib.util.spec_from_file_location(
    "gear_labels", Path(__file__).resolve().parents[1] / "bench" / "gear_labels.py"
)
gear_labels = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(gear_labels)


def test_counts_only_throttles_in_the_other_gear_while_moving() -> None:
    # (speed, engaged gear, pedal, reverse label)
    rows = [
        (1.0, 0, 0.5, 1),  # counted: moving forward, reverse with throttle
        (1.0, 0, -1.0, 1),  # brake: not counted
        (0.01, 0, 0.5, 1),  # standing: the shift engages
        (-0.6, 1, 0.4, 0),  # counted: moving backwards in reverse, forward with throttle
        (-0.6, 1, 0.4, 1),  # the engaged gear
    ]
    state = np.array([[r[0], 0.0, 0.0, r[1]] for r in rows], dtype=np.float32)
    actions = np.array([[r[2], 0.0, r[3]] for r in rows], dtype=np.float32)
    assert gear_labels.moving_other_gear_throttle(actions, state) == 2
