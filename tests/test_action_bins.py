"""ActionBins: the shared discrete control values (gym_parking.action_bins)."""

import json

import numpy as np
import pytest

from gym_parking.action_bins import ACTION_BINS_RELPATH, DEFAULT_ACTION_BINS, ActionBins, power_bins


def test_default_bins_design():
    b = DEFAULT_ACTION_BINS
    assert b.sizes == (41, 61, 2)
    for values in (b.throttle_brake, b.steer):
        v = np.asarray(values)
        assert v[0] == -1.0 and v[-1] == 1.0 and 0.0 in values
        np.testing.assert_allclose(v, -v[::-1])  # symmetric
        gaps = np.diff(v)
        mid = len(v) // 2
        # Denser near zero than near the ends.
        assert gaps[mid] < gaps[0] / 10 and gaps[mid] < gaps[-1] / 10
    assert b.reverse == (0.0, 1.0)


def test_snap_rounds_to_nearest_never_truncates():
    # E2E Parking's uniform 201-bin grid: 0.15 throttle must be bin 115 (its truncation gave 114).
    uniform = ActionBins(throttle_brake=tuple(np.linspace(-1, 1, 201)), steer=tuple(np.linspace(-1, 1, 201)))
    idx = uniform.to_indices(np.array([0.15, -0.999, 1.0]))
    assert idx.tolist() == [115, 0, 1]
    # Just below a bin centre rounds up to it; just above the midpoint rounds to the upper neighbour.
    v = np.asarray(DEFAULT_ACTION_BINS.steer)
    k = 45
    below = v[k] - 1e-4
    above_mid = (v[k] + v[k + 1]) / 2 + 1e-6
    snapped = DEFAULT_ACTION_BINS.snap(np.array([[0.0, below, 0.0], [0.0, above_mid, 1.0]]))
    assert snapped[0, 1] == pytest.approx(v[k]) and snapped[1, 1] == pytest.approx(v[k + 1])


def test_indices_round_trip_and_idempotent_snap():
    rng = np.random.default_rng(0)
    a = rng.uniform(-1.2, 1.2, size=(50, 3))  # includes out-of-range values: they clamp to the end bins
    s = DEFAULT_ACTION_BINS.snap(a)
    assert np.all(np.abs(s[:, :2]) <= 1.0) and set(np.unique(s[:, 2])) <= {0.0, 1.0}
    np.testing.assert_array_equal(DEFAULT_ACTION_BINS.snap(s), s)
    idx = DEFAULT_ACTION_BINS.to_indices(s)
    np.testing.assert_array_equal(DEFAULT_ACTION_BINS.from_indices(idx), s)
    # Snapping moves a value by at most half of the local gap.
    v = np.asarray(DEFAULT_ACTION_BINS.throttle_brake)
    inside = np.clip(a[:, 0], -1, 1)
    assert np.all(np.abs(s[:, 0] - inside) <= np.max(np.diff(v)) / 2 + 1e-9)


def test_dict_json_and_dataset_root(tmp_path):
    b = ActionBins(throttle_brake=power_bins(11, 1.5), steer=power_bins(21, 2.0))
    d = json.loads(json.dumps(b.to_dict()))
    assert ActionBins.from_dict(d) == b
    (tmp_path / "meta").mkdir()
    b.save(tmp_path / ACTION_BINS_RELPATH)
    assert ActionBins.from_dataset_root(tmp_path) == b
    assert ActionBins.from_dataset_root(tmp_path / "nowhere") is None


@pytest.mark.parametrize(
    "kwargs",
    [
        {"steer": (0.0, -0.5, 1.0)},  # not increasing
        {"throttle_brake": (-1.5, 0.0, 1.0)},  # out of [-1, 1]
        {"reverse": (0.0, 0.5)},
    ],
)
def test_invalid_bins_raise(kwargs):
    with pytest.raises(ValueError):
        ActionBins(**kwargs)


def test_power_bins_needs_odd_count():
    with pytest.raises(ValueError):
        power_bins(10, 2.0)
