"""bench/standing_info_probe.py: the AUC, the episode split, the feature sets and the classifier on toy data."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_SPEC = importlib.util.spec_from_file_location(
    "standing_info_probe", Path(__file__).resolve().parents[1] / "bench" / "standing_info_probe.py"
)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)


def test_roc_auc_known_values() -> None:
    lab = np.array([0, 0, 1, 1])
    assert probe.roc_auc(np.array([0.1, 0.2, 0.8, 0.9]), lab) == pytest.approx(1.0)
    assert probe.roc_auc(np.array([0.9, 0.8, 0.2, 0.1]), lab) == pytest.approx(0.0)
    assert probe.roc_auc(np.full(4, 0.5), lab) == pytest.approx(0.5)  # all tied: chance
    # one positive above both negatives, one between them: 3 of the 4 pairs ordered
    assert probe.roc_auc(np.array([0.1, 0.5, 0.3, 0.9]), lab) == pytest.approx(0.75)
    with pytest.raises(ValueError, match="both classes"):
        probe.roc_auc(np.array([0.1, 0.2]), np.array([1, 1]))


def test_episode_split_holds_out_whole_episodes() -> None:
    episode = np.repeat(np.arange(10), 5)
    test = probe.episode_split(episode, 0.2, seed=3)
    held = np.unique(episode[test])
    assert len(held) == 2
    assert not set(held) & set(np.unique(episode[~test]))  # no episode on both sides
    assert np.array_equal(test, probe.episode_split(episode, 0.2, seed=3))  # the same seed, the same split
    with pytest.raises(ValueError, match="test_share"):
        probe.episode_split(episode, 1.0, seed=0)


def test_feature_sets_have_their_widths() -> None:
    n, k, h = 6, 4, 10
    state, goal, peds = np.zeros((n, 4)), np.zeros((n, 3)), np.zeros((n, k, h, 7))
    widths = [probe.features(state, goal, peds, w).shape[1] for w in probe.FEATURE_SETS]
    assert widths == [7, 7 + k * 7, 7 + k * h * 7]
    with pytest.raises(ValueError, match="unknown feature set"):
        probe.features(state, goal, peds, "everything")


def test_classifier_finds_a_rule_only_the_walkers_carry() -> None:
    # The label is "the first walker stands ahead of the car" (x > 0.5 m): the ego-only features cannot see it,
    # the walker features can.
    rng = np.random.default_rng(0)
    n = 1200
    state, goal = rng.normal(size=(n, 4)), rng.normal(size=(n, 3))
    peds = np.zeros((n, 2, 3, 7))
    peds[:, :, :, :2] = rng.uniform(-3, 3, size=(n, 2, 1, 2))
    peds[..., 6] = 1.0
    label = (peds[:, 0, -1, 0] > 0.5).astype(np.float32)
    test = np.arange(n) >= 900
    aucs = {}
    for which in probe.FEATURE_SETS[:2]:
        x = probe.features(state, goal, peds, which)
        _, s_te = probe.fit_and_score(x[~test], label[~test], x[test], epochs=40, seed=0)
        aucs[which] = probe.roc_auc(s_te, label[test])
    assert aucs["ego + goal"] < 0.65
    assert aucs["ego + goal + walkers now"] > 0.9
