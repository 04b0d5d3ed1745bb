"""Row-against-row comparison of two benchmark tables: Fisher's exact test and the run pairing."""

from __future__ import annotations

import gzip
import json
import math
from pathlib import Path

import numpy as np
import pytest

from lerobot_parkformer.benchmark import compare as C
from lerobot_parkformer.benchmark import metrics as M


def test_fisher_exact_matches_known_values() -> None:
    # Fisher's lady tasting tea: 3 of 4 against 1 of 4 -> p = 34/70.
    assert C.fisher_exact_two_sided(3, 4, 1, 4) == pytest.approx(34 / 70, rel=1e-12)
    # All against none in 10 + 10: 2 / C(20, 10).
    assert C.fisher_exact_two_sided(10, 10, 0, 10) == pytest.approx(2 / math.comb(20, 10), rel=1e-12)
    # Equal proportions: the observed table is the most likely one, so every table counts and p = 1.
    assert C.fisher_exact_two_sided(5, 10, 5, 10) == pytest.approx(1.0)
    # Symmetric in the two arms and under swapping success / failure.
    p = C.fisher_exact_two_sided(244, 384, 220, 384)
    assert p == pytest.approx(C.fisher_exact_two_sided(220, 384, 244, 384), rel=1e-12)
    assert p == pytest.approx(C.fisher_exact_two_sided(384 - 244, 384, 384 - 220, 384), rel=1e-12)
    assert 0.08 < p < 0.10  # the session-14 street SR comparison quoted in docs/benchmark.md (p 0.09)
    # Degenerate margins: no successes at all.
    assert C.fisher_exact_two_sided(0, 5, 0, 7) == 1.0
    # Pooled counts (two 384-run rows a side) once overflowed a float; the p stays symmetric and in (0, 1].
    pooled = C.fisher_exact_two_sided(498, 768, 451, 768)
    assert 0.0 < pooled < 0.05
    assert pooled == pytest.approx(C.fisher_exact_two_sided(451, 768, 498, 768), rel=1e-12)
    assert C.fisher_exact_two_sided(1500, 3000, 1500, 3000) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="0 <= k <= n"):
        C.fisher_exact_two_sided(6, 5, 0, 5)


def _run(slot: int, pose: int, rep: int, termination: str, collided: tuple[str, ...] = ()) -> dict:
    rec = M.RunRecord(
        scenario="parallel",
        target_slot=slot,
        start_pose_index=pose,
        repetition=rep,
        seed=1000 * slot + 10 * pose + rep,
        termination=termination,
        position_error=0.0,
        orientation_error=0.0,
        longitudinal_error=0.0,
        lateral_error=0.0,
        elapsed_time=10.0,
        steps=100,
        final_pose=(0.0, 0.0, 0.0),
        slot_pose=(0.0, 0.0, 0.0),
        collided_with=list(collided),
    )
    return rec.to_dict()


def _table(path: Path, row: str, outcomes: list[str], digest: str = "abc") -> Path:
    runs = []
    for i, what in enumerate(outcomes):
        slot, pose = (1, 0) if i < 4 else (5, 1)
        kind, _, hit = what.partition(":")
        runs.append(_run(slot, pose, i % 4, kind, (hit,) if hit else ()))
    table = {"scenarios": {"parallel": {"protocol": {"digest": digest}, "rows": {row: {"runs": runs}}}}}
    path.write_text(json.dumps(table))
    return path


def test_compare_counts_each_event_per_group(tmp_path: Path) -> None:
    a = _table(tmp_path / "a.json", "a", ["success"] * 4 + ["collision:obstacle"] * 4)
    b = _table(
        tmp_path / "b.json",
        "b",
        ["success", "success", "timeout", "collision:vehicle"] + ["success"] * 3 + ["collision:obstacle"],
    )
    name_a, ra = C.load_row(str(a))  # a single row: the name may be left out
    name_b, rb = C.load_row(f"{b}:b")
    assert (name_a, name_b) == ("a", "b")
    rows = {r["what"]: r for r in C.compare_scenario(ra["parallel"], rb["parallel"], by_pose=True)}
    assert (rows["SR"]["a"], rows["SR"]["b"], rows["SR"]["n"]) == (4, 5, 8)
    assert (rows["CR"]["a"], rows["CR"]["b"]) == (4, 2)
    assert (rows["TR"]["a"], rows["TR"]["b"]) == (0, 1)
    assert (rows["collision with obstacle"]["a"], rows["collision with obstacle"]["b"]) == (4, 1)
    assert (rows["collision with vehicle"]["a"], rows["collision with vehicle"]["b"]) == (0, 1)
    # Per slot and per (slot, pose): counted over that group's runs only.
    assert (rows["slot 1"]["a"], rows["slot 1"]["b"], rows["slot 1"]["n"]) == (4, 2, 4)
    assert (rows["slot 5 pose 1"]["a"], rows["slot 5 pose 1"]["b"], rows["slot 5 pose 1"]["n"]) == (0, 3, 4)
    assert rows["slot 5 pose 1"]["p"] == pytest.approx(C.fisher_exact_two_sided(0, 4, 3, 4))
    # The CLI prints the same table.
    assert C.main([str(a), f"{b}:b", "--by-pose", "--json", str(tmp_path / "cmp.json")]) == 0
    saved = json.loads((tmp_path / "cmp.json").read_text())
    assert saved["scenarios"]["parallel"][0] == {
        "what": "SR",
        "a": 4,
        "b": 5,
        "n": 8,
        "n_b": 8,
        "p": rows["SR"]["p"],
        "p_cells": rows["SR"]["p_cells"],
    }
    # The cell test is given for the headline rates only.
    assert rows["slot 1"]["p_cells"] is None and rows["collision with obstacle"]["p_cells"] is None


def test_compare_refuses_rows_that_do_not_pair_up(tmp_path: Path) -> None:
    a = _table(tmp_path / "a.json", "a", ["success"] * 8, digest="one")
    b = _table(tmp_path / "b.json", "b", ["success"] * 8, digest="two")
    _, ra = C.load_row(str(a))
    _, rb = C.load_row(str(b))
    with pytest.raises(ValueError, match="different protocols"):
        C.compare_scenario(ra["parallel"], rb["parallel"])
    with pytest.raises(ValueError, match="no row 'c'"):
        C.load_row(f"{a}:c")
    with pytest.raises(ValueError, match="no such file"):
        C.load_row(str(tmp_path / "missing.json"))
    gz = tmp_path / "a.json.gz"
    gz.write_bytes(gzip.compress(a.read_bytes()))
    assert C.load_row(f"{gz}:a")[1] == ra  # the gzipped table reads the same
    (tmp_path / "cut.json.gz").write_bytes(gz.read_bytes()[:20])
    with pytest.raises(ValueError, match="not a readable gzip file"):
        C.load_row(str(tmp_path / "cut.json.gz"))
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        C.load_row(str(tmp_path / "bad.json"))
    with pytest.raises(SystemExit, match="different protocols"):
        C.main([str(a), str(b)])


def test_compare_pools_rows_joined_by_plus(tmp_path: Path) -> None:
    a1 = _table(tmp_path / "a1.json", "a1", ["success"] * 4 + ["collision:obstacle"] * 4)
    a2 = _table(tmp_path / "a2.json", "a2", ["success"] * 6 + ["timeout"] * 2)
    b = _table(tmp_path / "b.json", "b", ["success"] * 2 + ["timeout"] * 6)
    name, pooled = C.load_pooled(f"{a1}+{a2}:a2")
    assert name == "a1+a2" and len(pooled["parallel"]["row"]["runs"]) == 16
    _, single = C.load_pooled(str(b))  # one spec: load_row's answer
    assert single == C.load_row(str(b))[1]
    # Pooled against pooled: counts over 16 runs a side, the p of those counts.
    _, b2 = C.load_pooled(f"{b}+{b}")
    rows = {r["what"]: r for r in C.compare_scenario(pooled["parallel"], b2["parallel"])}
    assert (rows["SR"]["a"], rows["SR"]["b"], rows["SR"]["n"]) == (10, 4, 16)
    assert rows["SR"]["p"] == pytest.approx(C.fisher_exact_two_sided(10, 16, 4, 16))
    assert (rows["slot 1"]["a"], rows["slot 1"]["n"]) == (8, 8)
    # Pooled against a single row (two seeds against one): Fisher's test over each side's own total, and no cell
    # test (it swaps whole cells and needs as many runs per cell on each side).
    rows = {r["what"]: r for r in C.compare_scenario(pooled["parallel"], single["parallel"])}
    assert (rows["SR"]["a"], rows["SR"]["n"], rows["SR"]["b"], rows["SR"]["n_b"]) == (10, 16, 2, 8)
    assert rows["SR"]["p"] == pytest.approx(C.fisher_exact_two_sided(10, 16, 2, 8))
    assert rows["SR"]["p"] != pytest.approx(C.fisher_exact_two_sided(10, 16, 2, 16))
    assert all(r["p_cells"] is None for r in rows.values())
    # A collision kind only one side has is counted over each side's runs.
    assert (rows["collision with obstacle"]["a"], rows["collision with obstacle"]["n_b"]) == (4, 8)
    assert (rows["slot 1"]["n"], rows["slot 1"]["n_b"]) == (8, 4)
    assert "| SR | 10 | 2 | 16 / 8 |" in C.markdown("a", "b", "parallel", list(rows.values()))
    other = _table(tmp_path / "o.json", "o", ["success"] * 8, digest="other")
    with pytest.raises(ValueError, match="different parallel protocols"):
        C.load_pooled(f"{a1}+{other}")
    assert C.main([f"{a1}+{a2}", f"{b}+{b}", "--json", str(tmp_path / "pool.json")]) == 0
    saved = json.loads((tmp_path / "pool.json").read_text())
    assert saved["scenarios"]["parallel"][0]["n"] == 16


def test_compare_errors_bootstraps_the_difference_over_successes(tmp_path: Path) -> None:
    def table(path: Path, errors: list[float], failures: int) -> dict:
        runs = []
        for i, pe in enumerate(errors + [9.9] * failures):  # failures' errors must not count
            d = _run(1, i, 0, "success" if i < len(errors) else "timeout")
            d["position_error"], d["orientation_error"] = pe, 10 * pe
            runs.append(d)
        proto = {"digest": "abc"}
        path.write_text(
            json.dumps({"scenarios": {"parallel": {"protocol": proto, "rows": {"r": {"runs": runs}}}}})
        )
        return C.load_row(str(path))[1]["parallel"]

    a = table(tmp_path / "a.json", [0.10, 0.12, 0.14, 0.16], failures=2)
    b = table(tmp_path / "b.json", [0.20, 0.22, 0.24, 0.26, 0.18, 0.30], failures=0)
    pe, oe = C.compare_errors(a, b, resamples=2000, seed=0)
    assert (pe["what"], pe["n_a"], pe["n_b"]) == ("PE (m)", 4, 6)
    assert pe["a"] == pytest.approx(0.13) and pe["b"] == pytest.approx(0.2333333, rel=1e-6)
    assert pe["diff"] == pytest.approx(pe["b"] - pe["a"])
    lo, hi = pe["ci95"]
    assert 0.0 < lo < pe["diff"] < hi < 0.2  # clearly above zero, and a real interval around the difference
    assert oe["diff"] == pytest.approx(10 * pe["diff"])
    # A row against itself: no difference, an interval around zero; the same seed gives the same interval.
    self_cmp = C.compare_errors(a, a, resamples=500, seed=3)[0]
    assert self_cmp["diff"] == 0.0 and self_cmp["ci95"][0] < 0.0 < self_cmp["ci95"][1]
    assert self_cmp == C.compare_errors(a, a, 500, 3)[0] != C.compare_errors(a, a, 500, 4)[0]
    # A row without a success has no mean and no interval; bad resample counts are refused.
    none = table(tmp_path / "n.json", [], failures=4)
    assert C.compare_errors(a, none)[0]["b"] is None and C.compare_errors(a, none)[0]["ci95"] is None
    with pytest.raises(ValueError, match="resamples"):
        C.compare_errors(a, b, resamples=0)
    # The CLI writes them beside the counts.
    assert (
        C.main([str(tmp_path / "a.json"), str(tmp_path / "b.json"), "--json", str(tmp_path / "cmp.json")])
        == 0
    )
    saved = json.loads((tmp_path / "cmp.json").read_text())
    assert saved["errors"]["parallel"][0]["ci95"] == pytest.approx(C.compare_errors(a, b)[0]["ci95"])


def _cells_table(path: Path, row: str, wins: dict[tuple[int, int], int], reps: int = 8) -> dict:
    """A parallel table whose (slot, pose) cells park ``wins[cell]`` of ``reps`` repetitions; the rest time out."""
    runs = [
        _run(slot, pose, rep, "success" if rep < k else "timeout")
        for (slot, pose), k in wins.items()
        for rep in range(reps)
    ]
    path.write_text(
        json.dumps(
            {"scenarios": {"parallel": {"protocol": {"digest": "abc"}, "rows": {row: {"runs": runs}}}}}
        )
    )
    return C.load_row(str(path))[1]["parallel"]


def test_cell_test_counts_cells_not_runs(tmp_path: Path) -> None:
    # Four cells that A never parks and B always parks, twelve both park: Fisher over the 128 runs calls it
    # overwhelming, but only 4 cells differ, and 2 of the 16 sign patterns are as extreme: p = 1/8.
    cells = [(slot, pose) for slot in (1, 3) for pose in range(8)]
    a = _cells_table(tmp_path / "a.json", "a", {c: (0 if i < 4 else 8) for i, c in enumerate(cells)})
    b = _cells_table(tmp_path / "b.json", "b", {c: 8 for c in cells})
    rows = {r["what"]: r for r in C.compare_scenario(a, b)}
    assert (rows["SR"]["a"], rows["SR"]["b"], rows["SR"]["n"]) == (96, 128, 128)
    assert rows["SR"]["p"] < 1e-9
    assert rows["SR"]["p_cells"] == pytest.approx(2 / 16)
    assert rows["TR"]["p_cells"] == pytest.approx(2 / 16)  # the timeouts are the same cells' complement
    assert rows["CR"]["p_cells"] == 1.0  # no collision on either side
    # A row against itself: p = 1 for every headline rate.
    assert all(r["p_cells"] == 1.0 for r in C.compare_scenario(a, a) if r["p_cells"] is not None)
    # Cells that differ both ways cancel: +8 in two cells, -8 in two cells -> the sum is 0, p = 1.
    mixed = _cells_table(
        tmp_path / "m.json", "m", {c: (8 if i < 2 else 0 if i < 4 else 8) for i, c in enumerate(cells)}
    )
    flipped = _cells_table(tmp_path / "f.json", "f", {c: (0 if i < 2 else 8) for i, c in enumerate(cells)})
    assert {r["what"]: r for r in C.compare_scenario(mixed, flipped)}["SR"]["p_cells"] == 1.0
    # The same number of runs spread over other cells does not pair up cell by cell: refused, naming the cells.
    lopsided = _cells_table(tmp_path / "l.json", "l", {(1, 0): 8, (1, 1): 8}, reps=8)
    one_cell = _cells_table(tmp_path / "o.json", "o", {(1, 0): 16}, reps=16)
    with pytest.raises(ValueError, match="different numbers of runs"):
        C.compare_scenario(lopsided, one_cell)


def test_sign_flip_exact_and_sampled_agree() -> None:
    rng = np.random.default_rng(5)
    diffs = rng.integers(-3, 6, size=C.EXACT_CELLS)  # at the exact limit
    exact = C.sign_flip_p(diffs)
    # The exact p against a large sample of random sign patterns drawn here.
    d = diffs[diffs != 0]
    signs = rng.choice(np.array([-1, 1]), size=(40000, d.size))
    sampled = float((np.abs((signs * d).sum(axis=1)) >= abs(int(d.sum()))).mean())
    assert exact == pytest.approx(sampled, abs=0.01)
    # Above the limit the test samples, seeded: the same seed gives the same p, never zero; twice the cells
    # with the same differences are stronger evidence (a smaller p).
    many = np.concatenate([diffs, diffs])
    p1, p2 = C.sign_flip_p(many, resamples=5000, seed=1), C.sign_flip_p(many, resamples=5000, seed=1)
    assert p1 == p2 and 0.0 < p1 < exact
    assert C.sign_flip_p(np.zeros(7, dtype=np.int64)) == 1.0
    with pytest.raises(ValueError, match="resamples"):
        C.sign_flip_p(many, resamples=0)


def _t_tail_by_quadrature(t: float, df: float) -> float:
    """P(|T| >= |t|) from Student's density integrated numerically (trapezoid on a fine grid): an independent check."""
    x = np.linspace(0.0, abs(t), 200001)
    log_c = math.lgamma((df + 1) / 2) - math.lgamma(df / 2) - 0.5 * math.log(df * math.pi)
    pdf = np.exp(log_c - (df + 1) / 2 * np.log1p(x * x / df))
    return 1.0 - 2.0 * float(np.trapezoid(pdf, x))


def test_student_t_p_matches_closed_forms_and_quadrature() -> None:
    for t in (0.3, 1.0, 2.5, 7.0):
        assert C.student_t_two_sided_p(t, 1.0) == pytest.approx(1 - 2 / math.pi * math.atan(t), rel=1e-10)
        assert C.student_t_two_sided_p(-t, 2.0) == pytest.approx(1 - t / math.sqrt(2 + t * t), rel=1e-10)
        for df in (2.7, 4.0, 13.3):  # Welch's df are not whole
            assert C.student_t_two_sided_p(t, df) == pytest.approx(_t_tail_by_quadrature(t, df), abs=1e-7)
    assert C.student_t_two_sided_p(1.959964, 1e7) == pytest.approx(0.05, abs=1e-5)  # the normal limit
    assert C.student_t_two_sided_p(0.0, 3.0) == 1.0
    # I_x(a, 1) = x**a and the symmetry I_x(a, b) = 1 - I_{1-x}(b, a).
    assert C.incomplete_beta(2.5, 1.0, 0.3) == pytest.approx(0.3**2.5, rel=1e-10)
    assert C.incomplete_beta(3.0, 0.5, 0.8) == pytest.approx(1 - C.incomplete_beta(0.5, 3.0, 0.2), rel=1e-10)
    with pytest.raises(ValueError, match="degrees of freedom"):
        C.student_t_two_sided_p(1.0, 0.0)
    with pytest.raises(ValueError, match="0 <= x <= 1"):
        C.incomplete_beta(1.0, 1.0, 1.5)


def test_welch_and_permutation_on_hand_made_samples() -> None:
    # Means 2 and 5, both variances 1: t = 3 / sqrt(2/3), df = 4 exactly.
    t, df, p = C.welch_t_test([1.0, 2.0, 3.0], [4.0, 5.0, 6.0])
    assert t == pytest.approx(3 / math.sqrt(2 / 3)) and df == pytest.approx(4.0)
    assert p == pytest.approx(_t_tail_by_quadrature(t, 4.0), abs=1e-7) and 0.01 < p < 0.05
    assert C.welch_t_test([1.0, 1.0], [2.0, 2.0]) == (None, None, None)  # no spread at all: undefined
    with pytest.raises(ValueError, match="at least two values"):
        C.welch_t_test([1.0], [2.0, 3.0])
    # Three against three, fully separated: the two extreme splits of 20, p = 0.1, never below 0.05.
    assert C.label_permutation_p([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]) == pytest.approx(0.1)
    assert C.label_permutation_p([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]) == 1.0
    # {3} against {1, 2}: the splits {3} and {1} differ by 1.5 in means, {2} by 0: p = 2 / 3.
    assert C.label_permutation_p([3.0], [1.0, 2.0]) == pytest.approx(2 / 3)


def test_compare_seeds_tests_the_spread_between_pooled_rows(tmp_path: Path) -> None:
    def member(name: str, wins: int) -> Path:
        return _table(tmp_path / f"{name}.json", name, ["success"] * wins + ["timeout"] * (8 - wins))

    a = "+".join(str(member(f"a{i}", w)) for i, w in enumerate((4, 6, 5)))
    b = "+".join(str(member(f"b{i}", w)) for i, w in enumerate((2, 1, 3)))
    (_, pa), (_, pb) = C.load_pooled(a), C.load_pooled(b)
    rows = {r["what"]: r for r in C.compare_seeds(pa["parallel"], pb["parallel"])}
    sr = rows["SR"]
    assert sr["a"] == [50.0, 75.0, 62.5] and sr["b"] == [25.0, 12.5, 37.5]
    assert sr["mean_a"] == pytest.approx(62.5) and sr["mean_b"] == pytest.approx(25.0)
    assert sr["p_welch"] == pytest.approx(C.welch_t_test(sr["a"], sr["b"])[2]) and sr["df"] == pytest.approx(
        4.0
    )
    assert sr["p_permutation"] == pytest.approx(0.1)
    assert rows["TR"]["p_welch"] == pytest.approx(sr["p_welch"])  # every failure here is a timeout
    assert rows["CR"]["p_welch"] is None  # no collision anywhere: no spread, undefined
    assert rows["PE (m)"]["a"] == [0.0, 0.0, 0.0]
    # Members without a success have no PE / OE: their tests are left out, not made up.
    none = "+".join(str(member(f"n{i}", 0)) for i in range(2))
    _, pn = C.load_pooled(none)
    assert {r["what"]: r for r in C.compare_seeds(pa["parallel"], pn["parallel"])}["OE (deg)"][
        "p_welch"
    ] is None
    # One member a side has no spread to estimate: no seed-level rows, and the run-level tests are unchanged.
    _, single = C.load_pooled(str(tmp_path / "b0.json"))
    assert C.compare_seeds(pa["parallel"], single["parallel"]) == []
    assert C.main([a, b, "--json", str(tmp_path / "seeds.json")]) == 0
    saved = json.loads((tmp_path / "seeds.json").read_text())["seeds"]["parallel"]
    assert saved[0]["what"] == "SR" and saved[0]["p_permutation"] == pytest.approx(0.1)
    table = C.seeds_markdown("a", "b", list(rows.values()))
    assert "| SR | 50.00 / 75.00 / 62.50 | 25.00 / 12.50 / 37.50 | 62.50 | 25.00 |" in table
