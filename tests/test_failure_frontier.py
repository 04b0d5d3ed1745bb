"""bench/failure_frontier.py: the failure split of hand-made runs, and the whole script on hand-made tables."""

import gzip
import importlib.util
import json
from pathlib import Path

import cv2
import pytest

_SPEC = importlib.util.spec_from_file_location(
    "failure_frontier", Path(__file__).resolve().parents[1] / "bench" / "failure_frontier.py"
)
frontier = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(frontier)


def _run(kind: str, hit: list[str] | None = None) -> dict:
    return {
        "success": kind == "success",
        "collision": kind == "collision",
        "timeout": kind == "timeout",
        "collided_with": hit or [],
    }


def test_failure_split_counts_each_kind_once() -> None:
    runs = (
        [_run("success")] * 5
        + [_run("collision", ["pedestrian"]), _run("collision", ["vehicle", "pedestrian"])]
        + [_run("collision", ["obstacle"])]
        + [_run("timeout")] * 2
    )
    s = frontier.failure_split(runs)
    assert s["n"] == 10
    assert s["success"] == pytest.approx(50.0)
    assert s["pedestrian_hit"] == pytest.approx(20.0)  # a hit on a walker and a car is a walker hit
    assert s["other_collision"] == pytest.approx(10.0)
    assert s["timeout"] == pytest.approx(20.0)
    with pytest.raises(ValueError, match="no runs"):
        frontier.failure_split([])


def _table(path: Path, row: str, runs: list[dict], digest: str = "d1", quick: bool = False) -> str:
    protocol = {"scenario": "perpendicular", "quick": quick, "n_runs": len(runs), "digest": digest}
    table = {
        "meta": {},
        "scenarios": {"perpendicular": {"protocol": protocol, "rows": {row: {"runs": runs}}}},
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(gzip.compress(json.dumps(table).encode()))
    return str(path)


def test_script_keeps_the_full_protocol_and_sorts_by_hits_plus_timeouts(tmp_path: Path) -> None:
    good = [_run("success")] * 8 + [_run("collision", ["pedestrian"]), _run("timeout")]
    bad = [_run("success")] * 5 + [_run("timeout")] * 5
    paths = [
        _table(tmp_path / "a" / "table_good_perpendicular.json.gz", "good", good),
        _table(tmp_path / "b" / "table_bad_perpendicular.json.gz", "bad", bad),
        _table(tmp_path / "c" / "table_q_perpendicular.json.gz", "quick", good, quick=True),
        _table(tmp_path / "d" / "table_o_perpendicular.json.gz", "other", good, digest="d2"),
    ]
    out = tmp_path / "out"
    assert frontier.main([*paths, "--reference", "good", "--label", "bad", "--output-dir", str(out)]) == 0
    md = (out / "frontier_perpendicular.md").read_text()
    body = [line for line in md.splitlines() if line.startswith("| a/") or line.startswith("| b/")]
    assert body == [
        "| a/good | 10 | 80.00 | 10.00 | 0.00 | 10.00 | 20.00 |",
        "| b/bad | 10 | 50.00 | 0.00 | 0.00 | 50.00 | 50.00 |",
    ]
    assert "c/quick" not in md and "d/other" not in md  # a quick run and another protocol are left out
    img = cv2.imread(str(out / "frontier_perpendicular.png"))
    assert img is not None and img.shape == (480, 640, 3)
    with pytest.raises(SystemExit):
        frontier.main([*paths, "--reference", "nope", "--output-dir", str(out)])
