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


def test_stall_summary_reads_the_policy_go_probability_where_it_holds_against_the_expert() -> None:
    speed = np.array([0.0, 0.0, 0.0, 0.8])
    expert = np.array([[0.3, 0.0, 1.0], [0.3, 0.0, 1.0], [-1.0, 0.0, 1.0], [0.2, 0.0, 0.0]])
    policy = np.array([[-1.0, 0.0, 1.0], [0.2, 0.0, 1.0], [-1.0, 0.0, 1.0], [0.2, 0.0, 0.0]])
    # Only step 0 is "expert pulls away, policy holds": its probability counts, the others do not.
    go_prob = np.array([0.3, 0.9, 0.05, np.nan])
    s = stall_probe.stall_summary(speed, expert, policy, go_prob)
    assert s["expert_go_policy_hold"] == 1
    assert s["go_prob_sum_expert_go_policy_hold"] == pytest.approx(0.3)
    assert s["go_prob_ge_level_expert_go_policy_hold"] == 1
    with pytest.raises(ValueError, match="NaN"):
        stall_probe.stall_summary(speed, expert, policy, np.array([np.nan, 0.9, 0.05, np.nan]))
    with pytest.raises(ValueError, match="go_prob"):
        stall_probe.stall_summary(speed, expert, policy, np.zeros(3))
