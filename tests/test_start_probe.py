"""The start groups of bench/start_probe.py on the protocol's street."""

import importlib.util
from pathlib import Path

import numpy as np

from gym_parking.layout import LayoutOptions, make_scene
from lerobot_parkformer.benchmark.protocol import PAR_OFFSETS, start_pose

_SPEC = importlib.util.spec_from_file_location(
    "start_probe", Path(__file__).resolve().parents[1] / "bench" / "start_probe.py"
)
start_probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(start_probe)


def test_slot_5_starts_far_ahead_lie_beside_the_street_end_planter() -> None:
    # Held-out slot 5 ends the parking lane: the street's planter starts at the slot's front edge, 3.25 m ahead of
    # its centre, so every start from 3.6 m ahead on puts the car's centre beside it; no start of slot 1 does.
    scene5 = make_scene(LayoutOptions(scenario="parallel"), np.random.default_rng(0), 5)
    scene1 = make_scene(LayoutOptions(scenario="parallel"), np.random.default_rng(0), 1)
    for k, offset in enumerate(PAR_OFFSETS):
        x5 = start_pose("parallel", 5, k)[0]
        x1 = start_pose("parallel", 1, k)[0]
        expected = "beside_ahead" if offset >= 3.6 else "open"
        assert start_probe.start_group(scene5, x5) == expected, (k, offset)
        assert start_probe.start_group(scene1, x1) == "open", (k, offset)


def test_a_lane_closed_behind_the_target_is_beside_behind() -> None:
    opts = LayoutOptions(scenario="parallel", slot_split="train", par_lane_end_prob=1.0)
    found = set()
    for seed in range(40):
        scene = make_scene(opts, np.random.default_rng(seed), 4)
        group = start_probe.start_group(scene, scene.target.x - 7.0)
        ahead = start_probe.start_group(scene, scene.target.x + 7.0)
        assert group in ("beside_behind", "open") and ahead in ("beside_ahead", "open")
        found |= {group, ahead}
    assert {"beside_behind", "beside_ahead"} <= found
