"""bench/plan_info_probe.py: the per-step features on driven expert episodes (the plan and guard features, the
proxy hazards) and the chunked drive joining in seed order."""

import importlib
import sys
from pathlib import Path

import numpy as np

# Imported by name from bench/ (not from a file spec): the probe's worker processes unpickle its functions by
# module name, and spawned children inherit this sys.path.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
probe = importlib.import_module("plan_info_probe")


def test_drive_records_plan_guard_and_proxies_and_chunks_join_in_order() -> None:
    d = probe.drive(None, 2, 61000, 0.3, "perpendicular")
    n = len(d["episode"])
    assert set(np.unique(d["episode"])) == {0, 1}
    assert d["plan"].shape == (n, probe.PLAN_WIDTH) and d["guard"].shape == (n, probe.GUARD_WIDTH)
    assert d["proxy"].shape == (n, len(probe.PROXY_NAMES))
    assert np.isnan(d["p_go"]).all()  # the expert alone: no network to score
    assert sum(d["outcomes"].values()) == 2
    followed = d["plan"][:, -1] == 1.0
    assert followed.any()
    # Followed plans start ahead of or behind the car along its axis: the first point lies within the lookahead.
    first = d["plan"][followed, :2]
    assert np.all(np.hypot(first[:, 0], first[:, 1]) <= 6.0 + 3.0)
    # Where the plan is driven to its end, its features are zeros and the plan's own hazard is off.
    assert np.all(d["plan"][~followed] == 0.0) and np.all(d["proxy"][~followed, 0] == 0.0)
    # The label holds whenever the guard sees a hazard on the plan (the label's reason says yield).
    hazard = d["guard"][:, 0] == 1.0
    assert hazard.any()
    assert np.all(d["action"][hazard, 0] <= -1.0)
    assert set(d["reason"][hazard]) <= {"yield", "shift"}
    assert np.array_equal(d["proxy"][:, 0], d["guard"][:, 0])  # the same test, computed twice
    # Two processes of one episode each give the frames of one process, episode numbers continued.
    joined = probe.drive_parallel(None, 2, 61000, 0.3, "perpendicular", workers=2)
    for k in ("state", "action", "episode", "plan", "guard", "proxy"):
        assert np.array_equal(joined[k], d[k]), k
    assert joined["outcomes"] == d["outcomes"]


def test_drive_with_the_arc_guard_holds_on_its_own_hazard() -> None:
    d = probe.drive(None, 2, 61000, 0.3, "perpendicular", yield_path="arc")
    hazard = d["guard"][:, 0] == 1.0  # the arc's hazard now, in the label's gear
    assert hazard.any()
    assert np.all(d["action"][hazard, 0] <= -1.0)
    # ... while the plan's hazard (the first proxy) is computed whatever the guard checks
    assert d["proxy"].shape[1] == len(probe.PROXY_NAMES)
