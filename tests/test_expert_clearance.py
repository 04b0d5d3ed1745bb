"""The table reading and grouping of bench/expert_clearance.py."""

import gzip
import importlib.util
import json
from pathlib import Path

_SPEC = importlib.util.spec_from_file_location(
    "expert_clearance", Path(__file__).resolve().parents[1] / "bench" / "expert_clearance.py"
)
expert_clearance = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(expert_clearance)


def _run(slot: int, pose: int, termination: str) -> dict:
    return {"target_slot": slot, "start_pose_index": pose, "termination": termination}


def test_collisions_are_counted_per_start_from_the_first_row(tmp_path: Path) -> None:
    runs = [_run(1, 0, "collision"), _run(1, 0, "success"), _run(1, 1, "timeout"), _run(3, 0, "collision")]
    other = [_run(1, 0, "collision")] * 4  # a second row must not be read
    table = {"scenarios": {"parallel": {"rows": {"policy": {"runs": runs}, "expert": {"runs": other}}}}}
    path = tmp_path / "table.json.gz"
    with gzip.open(path, "wt") as f:
        json.dump(table, f)
    got = expert_clearance.read_table_collisions(path, "parallel")
    assert got == {(1, 0): [1, 2], (1, 1): [0, 1], (3, 0): [1, 1]}


def test_summary_splits_each_slot_by_the_opening_clearance() -> None:
    def start(slot, pose, early, collisions):
        return {
            "target_slot": slot,
            "start_pose_index": pose,
            "expert_termination": "success",
            "min_clearance_m": 0.15,
            "min_clearance_early_m": early,
            "table_collisions": collisions,
            "table_runs": 8,
        }

    result = {"wall_s": 1.0, "starts": [start(1, 0, 0.2, 5), start(1, 1, 0.39, 3), start(1, 2, 0.8, 1)]}
    lines = expert_clearance.summarize(result, tight=0.4)
    assert "slot 1, opening clearance < 0.4 m: 2 starts, 8/16 table runs collided" in lines
    assert "slot 1, opening clearance >= 0.4 m: 1 starts, 1/8 table runs collided" in lines
