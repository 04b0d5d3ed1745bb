"""Where the lot's timeouts end, control (s26c, c30b-d) against bo (session 32), yo and bh (session 34) and yd
(session 35; the seeds whose tables are kept), from the kept per-run tables."""

import collections
import gzip
import json
from pathlib import Path

import numpy as np

R = "docs/results"


def runs(path: str) -> list[dict]:
    rows = json.load(gzip.open(path))["scenarios"]["perpendicular"]["rows"]
    return next(iter(rows.values()))["runs"]


ctrl = [f"{R}/full_aggregate_2026-12-20/table_s26c_perpendicular.json.gz"] + [
    f"{R}/control_seeds_2026-12-21/table_c30{x}_perpendicular.json.gz" for x in "bcd"
]
bo = [f"{R}/brake_onset_arm_2026-12-21/table_bo{x}_perpendicular.json.gz" for x in "abcd"]
kept = {
    arm: [f for x in "abcd" if Path(f := f"{R}/{folder}/table_{arm}{x}_perpendicular.json.gz").exists()]
    for arm, folder in (
        ("yo", "yield_onset_arm_2026-12-21"),
        ("bh", "yield_onset_arm_2026-12-21"),
        ("yd", "dagger_yo_round_2026-12-21"),
    )
}
for name, files in (("control", ctrl), ("bo", bo), *kept.items()):
    if not files:
        continue
    rs = [r for f in files for r in runs(f)]
    to = [r for r in rs if r["timeout"]]
    pe = np.array([r["position_error"] for r in to])
    poses = collections.Counter(r["start_pose_index"] for r in to)
    moved = np.array([np.hypot(*np.subtract(r["final_pose"][:2], r["start_pose"][:2])) for r in to])
    dyaw = np.degrees(
        [abs((r["final_pose"][2] - r["start_pose"][2] + np.pi) % (2 * np.pi) - np.pi) for r in to]
    )
    print(name, "timeouts", len(to), "of", len(rs), "by start pose", sorted(poses.items()))
    print("  final distance to the slot centre (m), 10/50/90 %:", np.percentile(pe, [10, 50, 90]).round(2))
    print("  distance from the start (m), 10/50/90 %:", np.percentile(moved, [10, 50, 90]).round(2))
    print("  heading change from the start (deg), 10/50/90 %:", np.percentile(dyaw, [10, 50, 90]).round(0))
    bins = ((0, 0.5), (0.5, 2), (2, 5), (5, 99))
    print(
        "  final distance < 0.5 / 0.5-2 / 2-5 / > 5 m:", [int(((pe >= a) & (pe < b)).sum()) for a, b in bins]
    )
