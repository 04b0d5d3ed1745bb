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


def test_variant_summary_reads_only_the_stall_steps() -> None:
    speed = np.array([0.0, 0.0, 0.0, 0.8])
    expert = np.array([[0.3, 0.0, 1.0], [0.3, 0.0, 1.0], [-1.0, 0.0, 1.0], [0.2, 0.0, 0.0]])
    policy = np.array([[-1.0, 0.0, 1.0], [-1.0, 0.0, 1.0], [-1.0, 0.0, 1.0], [0.2, 0.0, 0.0]])
    probs = np.array([[0.6, 0.1], [0.2, 0.7], [0.9, 0.9], [np.nan, np.nan]])
    s = stall_probe.variant_summary(speed, expert, policy, probs, ["a", "b"])
    # Steps 0 and 1 only (step 2: the expert holds too; step 3: moving).
    assert s["steps"] == 2
    assert s["a: go_prob_sum"] == pytest.approx(0.8) and s["a: go_prob_ge_0.5"] == 1
    assert s["b: go_prob_sum"] == pytest.approx(0.8) and s["b: go_prob_ge_0.5"] == 1
    with pytest.raises(ValueError, match="variant_probs"):
        stall_probe.variant_summary(speed, expert, policy, probs[:, :1], ["a", "b"])


def test_counterfactual_variants_change_only_their_input() -> None:
    from gym_parking.rig import BEV_CLASSES

    rng = np.random.default_rng(0)
    obs = {
        "agent_pos": np.array([0.0, 0.0, 0.1, 1.0], dtype=np.float32),
        "goal": np.ones(3, dtype=np.float32),
        "pedestrians": rng.normal(size=(4, 10, 7)).astype(np.float32),
        "bev": np.ones((len(BEV_CLASSES), 8, 8), dtype=np.uint8),
    }
    v = stall_probe.counterfactual_variants()
    no_peds = v["no pedestrians"](obs)
    assert not no_peds["pedestrians"].any()
    assert not no_peds["bev"][BEV_CLASSES.index("pedestrian")].any()
    assert no_peds["bev"][BEV_CLASSES.index("vehicle")].all()
    no_cars = v["no parked cars"](obs)
    assert not no_cars["bev"][BEV_CLASSES.index("vehicle")].any()
    assert no_cars["bev"][BEV_CLASSES.index("pedestrian")].all()
    flipped = v["other gear"](obs)
    assert flipped["agent_pos"][3] == 0.0 and flipped["agent_pos"][2] == np.float32(0.1)
    # The original observation is untouched.
    assert obs["pedestrians"].any() and obs["bev"].all() and obs["agent_pos"][3] == 1.0


def test_final_stop_context_reads_how_the_last_standstill_began() -> None:
    # Moving for 4 steps (the expert brakes on the last 2, its guard holds on the last one), then standing 3 steps.
    speed = np.array([1.0, 1.0, 0.6, 0.2, 0.0, 0.0, 0.01])
    label = np.array(
        [[0.3, 0, 0], [0.3, 0, 0], [-1.0, 0, 0], [-1.0, 0, 0], [0.3, 0, 0], [0.3, 0, 0], [0.3, 0, 0]]
    )
    guard = np.array([False, False, False, True, False, False, False])
    walker = np.array([9.0, 8.0, 7.0, 6.5, 5.5, 5.0, 4.0])
    c = stall_probe.final_stop_context(speed, label, guard, walker, lookback=4)
    assert c == {
        "stop_step": 4,
        "standing_steps": 3,
        "walker_distance_at_stop": 5.5,
        "expert_brake_share_before": 0.5,
        "expert_guard_share_before": 0.25,
    }
    # A run that ends moving has no final stop; one that never moved has no steps before it.
    assert stall_probe.final_stop_context(speed[:4], label[:4], guard[:4], walker[:4]) is None
    still = stall_probe.final_stop_context(np.zeros(3), label[:3], guard[:3], walker[:3])
    assert still["stop_step"] == 0 and np.isnan(still["expert_brake_share_before"])
    with pytest.raises(ValueError, match="expected"):
        stall_probe.final_stop_context(speed, label[:3], guard, walker)
