"""The tail counts of bench/stall_probe.py on a hand-made run tail."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_SPEC = importlib.util.spec_from_file_location(
    "stall_probe", Path(__file__).resolve().parents[1] / "bench" / "stall_probe.py"
)
stall_probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(stall_probe)


def test_stall_summary_counts_a_stall_at_a_gear_change() -> None:
    # Five steps: standing x3 (expert: reverse away, reverse away, hold), moving, standing (expert: forward away).
    speed = np.array([0.0, 0.01, -0.02, 0.8, 0.0])
    expert = np.array([[0.3, 0.0, 1.0], [0.3, 0.5, 1.0], [-1.0, 0.0, 1.0], [0.2, 0.0, 0.0], [0.1, 0.0, 0.0]])
    # The policy holds the brake in forward gear while standing, drives while moving, then pulls away forward.
    policy = np.array(
        [[-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.1, 0.0, 0.0]]
    )
    s = stall_probe.stall_summary(speed, expert, policy)
    assert s == {
        "steps": 5,
        "standing": 4,
        "expert_go_forward": 1,
        "expert_go_reverse": 2,
        "expert_hold": 1,
        "policy_hold": 3,
        "expert_go_policy_hold": 2,
        "expert_go_other_gear": 2,
    }


def test_stall_summary_rejects_mismatched_shapes() -> None:
    with pytest.raises(ValueError, match="expected"):
        stall_probe.stall_summary(np.zeros(3), np.zeros((3, 3)), np.zeros((2, 3)))
