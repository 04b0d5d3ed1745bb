"""The standing-label counts of bench/hold_labels.py on hand-made episodes."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_SPEC = importlib.util.spec_from_file_location(
    "hold_labels", Path(__file__).resolve().parents[1] / "bench" / "hold_labels.py"
)
hold_labels = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(hold_labels)


def _frames(rows: list[tuple[int, float, int, float, int, float]]) -> tuple[np.ndarray, ...]:
    """rows of (episode, speed, gear, pedal, reverse label, pedestrian distance or inf)."""
    ep = np.array([r[0] for r in rows])
    state = np.array([[r[1], 0.0, 0.0, r[2]] for r in rows], dtype=np.float32)
    actions = np.array([[r[3], 0.0, r[4]] for r in rows], dtype=np.float32)
    peds = np.zeros((len(rows), 2, 7), dtype=np.float32)
    for i, r in enumerate(rows):
        if np.isfinite(r[5]):
            peds[i, 0] = [r[5], 0.0, 0, 0, 0, 0, 1.0]
    return actions, state, peds, ep


def test_hold_label_stats_splits_the_standing_holds() -> None:
    inf = np.inf
    rows = [
        # episode 0: drive, stop, old-gear hold, gear-change hold, pull away, wait for a walker, go, final stop x2
        (0, 1.0, 0, 0.5, 0, inf),
        (0, 0.0, 0, -1.0, 0, inf),  # other (the old two-step gear change's first step)
        (0, 0.0, 0, -1.0, 1, inf),  # gear change
        (0, 0.0, 1, 0.3, 1, inf),  # standing go
        (0, -0.5, 1, 0.2, 1, inf),
        (0, 0.0, 1, -1.0, 1, 3.0),  # other, walker 3 m
        (0, 0.0, 1, -1.0, 1, 3.0),  # other
        (0, 0.0, 1, 0.2, 1, 5.0),  # standing go
        (0, -0.3, 1, -1.0, 1, inf),
        (0, 0.0, 1, -1.0, 1, inf),  # final
        (0, 0.0, 1, -1.0, 1, inf),  # final
        # episode 1: standing start, pulls away, ends moving (a collision)
        (1, 0.0, 0, 0.4, 0, inf),
        (1, 1.0, 0, 0.4, 0, inf),
    ]
    s = hold_labels.hold_label_stats(*_frames(rows))
    assert s["frames"] == 13 and s["episodes"] == 2
    assert s["standing"] == 9
    assert s["standing_go"] == 3
    assert s["standing_hold"] == 6
    assert s["hold_gear_change"] == 1
    assert s["hold_final_standstill"] == 2
    assert s["hold_other"] == 3
    assert s["hold_other_pedestrians"]["pedestrian_within_4m"] == pytest.approx(2 / 3)
    assert s["go_pedestrians"]["no_pedestrian"] == pytest.approx(2 / 3)
    assert s["moving_other_gear"] == 0 and s["moving_other_gear_throttle"] == 0
    # Streaks outside the final standstill: [old-gear hold, gear change] and the two walker frames.
    assert s["streaks_outside_final"] == 2
    assert s["streak_length_counts_1_2_3to9_10plus"] == [0, 2, 0, 0]


def test_hold_label_stats_rejects_frames_that_disagree() -> None:
    actions, state, peds, ep = _frames([(0, 0.0, 0, -1.0, 0, np.inf)] * 3)
    with pytest.raises(ValueError, match="frames disagree"):
        hold_labels.hold_label_stats(actions[:2], state, peds, ep)


def test_hold_label_stats_counts_gear_changes_asked_for_while_moving() -> None:
    inf = np.inf
    rows = [
        (0, 1.0, 0, 0.5, 1, inf),  # moving forward, label: reverse with throttle
        (0, 0.8, 0, -1.0, 1, inf),  # moving forward, label: brake in reverse
        (0, 0.0, 0, 0.5, 1, inf),  # standing: the shift engages, not counted
        (0, -0.5, 1, 0.4, 1, inf),  # moving in the engaged gear
    ]
    s = hold_labels.hold_label_stats(*_frames(rows))
    assert s["moving_other_gear"] == 2
    assert s["moving_other_gear_throttle"] == 1
