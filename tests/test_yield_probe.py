"""The frame groups of bench/yield_probe.py on a hand-made sequence of frames."""

import importlib.util
from pathlib import Path

import numpy as np

_SPEC = importlib.util.spec_from_file_location(
    "yield_probe", Path(__file__).resolve().parents[1] / "bench" / "yield_probe.py"
)
yield_probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(yield_probe)


def test_frame_groups_pick_yield_onsets_and_sustained_yields():
    n = 6
    actions = np.zeros((n, 3), np.float32)
    actions[:, 0] = [0.5, -1.0, -1.0, 0.5, -1.0, -1.0]  # brake onsets at 1 and 4; frame 4 starts episode 1
    state = np.zeros((n, 4), np.float32)
    state[:, 0] = 1.0  # all moving
    peds = np.zeros((n, 2, 3, 7), np.float32)
    peds[:3, 0, -1] = [3.0, 0.0, 0, 0, 0, 0, 1.0]  # episode 0: a pedestrian 3 m ahead
    peds[3:, 1, -1] = [9.0, 0.0, 0, 0, 0, 0, 1.0]  # episode 1: 9 m away (not near at 6 m)
    peds[3:, 0, -1] = [1.0, 0.0, 0, 0, 0, 0, 0.0]  # ... and a masked (absent) row at 1 m
    episode = np.array([0, 0, 0, 1, 1, 1])
    g = yield_probe.frame_groups(actions, state, peds, episode, radius=6.0)
    onset, yielding, go, other = (g[k] for k in g)
    assert onset.tolist() == [False, True, False, False, False, False]
    assert yielding.tolist() == [False, True, True, False, False, False]
    assert go.tolist() == [True, False, False, False, False, False]
    # Frame 4 brakes after a moving frame of its episode with nobody within 6 m (the 1 m row is masked).
    assert other.tolist() == [False, False, False, False, True, False]
    # As the first frame of an episode it has no predecessor, so it is no onset.
    episode[3] = 0
    g = yield_probe.frame_groups(actions, state, peds, episode, radius=6.0)
    assert not list(g.values())[3].any()
    # A standing car is never a yield frame of these groups.
    state[:, 0] = 0.0
    g = yield_probe.frame_groups(actions, state, peds, episode, radius=6.0)
    assert not any(m.any() for m in g.values())


def test_standing_groups_split_the_stops_after_moving_by_label():
    # Episode 0: stands at the start (pull-away label), moves, stops and holds, then pulls away; episode 1 starts
    # standing with a hold label: no frame of it has moved yet.
    speed = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    pedal = [0.5, 0.5, -1.0, -1.0, 0.5, -1.0, 0.5]
    episode = np.array([0, 0, 0, 0, 0, 1, 1])
    actions = np.zeros((7, 3), np.float32)
    actions[:, 0] = pedal
    state = np.zeros((7, 4), np.float32)
    state[:, 0] = speed
    g = yield_probe.standing_groups(actions, state, episode)
    go, hold = (g[k] for k in g)
    assert go.tolist() == [False, False, False, False, True, False, False]
    assert hold.tolist() == [False, False, True, True, False, False, False]
    # A reversing car (negative speed) has moved too.
    state[1, 0] = -1.0
    g2 = yield_probe.standing_groups(actions, state, episode)
    assert all((g2[k] == g[k]).all() for k in g)
