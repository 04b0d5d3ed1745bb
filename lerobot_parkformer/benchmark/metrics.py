"""Per-run records -> the benchmark table (the paper's Table I metrics plus rates' confidence intervals).

Definitions (``n`` = runs of a row and scenario, ``S`` = the successful runs):

- **SR** (%) = 100 |S| / n. Success is the world's rule: stopped (|v| < 0.1 m/s) for 1 s inside |longitudinal| <= 1.0 m,
  |lateral| <= 0.6 m, heading <= 10 deg (either heading in the perpendicular lot), no collision, within 30 s.
- **PE** (m) = mean over S of the distance from the ego's body centre to the slot centre, at the end of the run.
- **OE** (deg) = mean over S of the absolute heading error against the slot axis (either heading for perpendicular).
- **CR** (%) = 100 (runs that ended by a collision with anything: parked car, pedestrian, wall, kerb, planter) / n.
  A collision ends the run in this world, so "any collision" and "ended by a collision" are the same runs.
- **TR** (%) timeout rate = 100 (runs that reached 30 s without success or collision) / n.
- other failures: leaving the map (``out_of_map``), counted in neither CR nor TR.
- **APT** (s) = mean over S of the episode's simulated time.
- **latency** (ms) = median over all control steps of the time one ``act``/``select_action`` call took (for a batched
  policy, one call for the whole batch; the batch size is reported next to it).
- **strict SR** (%) = 100 (successes whose final car footprint overlaps the slot's goal footprint by >= 95 % of the
  car's area) / n. The goal footprint is the car-sized rectangle (4.7 x 1.85 m) centred at the slot centre with the
  slot's heading; a rectangle is symmetric under a half turn, so "either heading" needs no special case.
  HOPE and tactics2d score parking this way.

Every rate comes with a 95 % Wilson score interval over the ``n`` runs:
``(p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)``, z = 1.959964. PE, OE and APT come with their standard
deviation and a normal 95 % interval of the mean (mean -+ 1.96 sd / sqrt(|S|)) -- over |S|, the successes, not n.
"""

from __future__ import annotations

import json
import math
import os
import platform
import statistics
import subprocess
from collections import defaultdict
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gym_parking.vehicle import VehicleParams, footprint

Z95 = 1.959963984540054
STRICT_OVERLAP = 0.95


@dataclass
class RunRecord:
    """What one closed-loop run produced."""

    scenario: str
    target_slot: int
    start_pose_index: int
    repetition: int
    seed: int
    termination: str | None
    """``success | collision | timeout | out_of_map`` (None if the run was cut off otherwise)."""
    position_error: float
    orientation_error: float
    longitudinal_error: float
    lateral_error: float
    elapsed_time: float
    steps: int
    final_pose: tuple[float, float, float]
    """(x, y, yaw) of the ego centre at the end."""
    slot_pose: tuple[float, float, float]
    """(x, y, yaw) of the target slot centre and goal heading."""
    collided_with: list[str] = field(default_factory=list)
    latency_ms: list[float] = field(default_factory=list)
    """Per-step inference times of this run (ms)."""
    overlap: float | None = None
    """Share of the car's footprint inside the goal footprint at the end (computed if None)."""
    start_pose: tuple[float, float, float] | None = None
    setup_ms: float | None = None
    """Time the agent took to set up the episode (the expert's planning at reset), ms."""

    @property
    def success(self) -> bool:
        return self.termination == "success"

    @property
    def collision(self) -> bool:
        return self.termination == "collision"

    @property
    def timeout(self) -> bool:
        return self.termination == "timeout"

    def to_dict(self) -> dict:
        d = asdict(self)
        d["success"] = self.success
        d["collision"] = self.collision
        d["timeout"] = self.timeout
        d["latency_ms"] = _median(self.latency_ms)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> RunRecord:
        names = {f for f in cls.__dataclass_fields__}
        kw = {k: v for k, v in d.items() if k in names}
        if not isinstance(kw.get("latency_ms", []), list):
            kw["latency_ms"] = [kw["latency_ms"]] if kw["latency_ms"] is not None else []
        for k in ("final_pose", "slot_pose", "start_pose"):
            if kw.get(k) is not None:
                kw[k] = tuple(kw[k])
        return cls(**kw)


# ---------------------------------------------------------------------------------------------- statistics
def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k/n (as fractions). (nan, nan) for n = 0."""
    if n <= 0:
        return (float("nan"), float("nan"))
    if not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n, got k={k}, n={n}")
    p = k / n
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def _median(xs: list[float]) -> float | None:
    return float(statistics.median(xs)) if xs else None


def _mean_stats(xs: list[float]) -> dict:
    if not xs:
        return {"mean": None, "sd": None, "ci95": [None, None], "n": 0}
    m = float(np.mean(xs))
    sd = float(np.std(xs, ddof=1)) if len(xs) > 1 else 0.0
    half = Z95 * sd / math.sqrt(len(xs))
    return {"mean": m, "sd": sd, "ci95": [m - half, m + half], "n": len(xs)}


def _rate(k: int, n: int) -> dict:
    lo, hi = wilson_interval(k, n)
    return {
        "pct": 100.0 * k / n if n else float("nan"),
        "k": k,
        "n": n,
        "ci95": [100.0 * lo, 100.0 * hi],
    }


# ---------------------------------------------------------------------------------------------- geometry
def footprint_overlap(
    car_pose: tuple[float, float, float],
    slot_pose: tuple[float, float, float],
    params: VehicleParams | None = None,
) -> float:
    """Area of (car footprint ∩ goal footprint) / area of the car footprint, in [0, 1].

    The goal footprint is the car-sized rectangle at the slot centre with the slot heading.
    """
    from shapely.geometry import Polygon

    params = params or VehicleParams()
    car = Polygon(footprint(*car_pose, params.length, params.width))
    goal = Polygon(footprint(*slot_pose, params.length, params.width))
    return float(car.intersection(goal).area / car.area)


def record_overlap(r: RunRecord) -> float:
    if r.overlap is None:
        r.overlap = footprint_overlap(r.final_pose, r.slot_pose)
    return r.overlap


def strict_success(r: RunRecord) -> bool:
    """A success whose final footprint overlaps the slot's goal footprint by at least ``STRICT_OVERLAP``."""
    return r.success and record_overlap(r) >= STRICT_OVERLAP


# ---------------------------------------------------------------------------------------------- summary
def summarize(records: list[RunRecord], batch_size: int | None = None) -> dict:
    """Metrics of one row on one scenario (see the module docstring)."""
    n = len(records)
    succ = [r for r in records if r.success]
    n_coll = sum(r.collision for r in records)
    n_to = sum(r.timeout for r in records)
    n_other = n - len(succ) - n_coll - n_to
    strict = [r for r in succ if strict_success(r)]
    lat_all = [x for r in records for x in r.latency_ms]
    per_slot: dict[int, list[bool]] = defaultdict(list)
    for r in records:
        per_slot[r.target_slot].append(r.success)
    terminations: dict[str, int] = defaultdict(int)
    for r in records:
        terminations[str(r.termination)] += 1
    collided: dict[str, int] = defaultdict(int)
    for r in records:
        if r.collision:
            for what in r.collided_with or ["unknown"]:
                collided[what] += 1
    return {
        "n_runs": n,
        "SR": _rate(len(succ), n),
        "strict_SR": _rate(len(strict), n),
        "CR": _rate(n_coll, n),
        "TR": _rate(n_to, n),
        "other_failure": _rate(n_other, n),
        "PE_m": _mean_stats([r.position_error for r in succ]),
        "OE_deg": _mean_stats([r.orientation_error for r in succ]),
        "abs_longitudinal_m": _mean_stats([abs(r.longitudinal_error) for r in succ]),
        "abs_lateral_m": _mean_stats([abs(r.lateral_error) for r in succ]),
        "APT_s": _mean_stats([r.elapsed_time for r in succ]),
        "overlap_success": _mean_stats([record_overlap(r) for r in succ]),
        "latency_ms": {
            "median": _median(lat_all),
            "p90": float(np.percentile(lat_all, 90)) if lat_all else None,
            "n_calls": len(lat_all),
            "batch_size": batch_size,
        },
        "setup_ms": {
            "median": _median([r.setup_ms for r in records if r.setup_ms is not None]),
            "max": max((r.setup_ms for r in records if r.setup_ms is not None), default=None),
        },
        "per_slot": {
            str(slot): {"k": int(sum(v)), "n": len(v), "pct": 100.0 * sum(v) / len(v)}
            for slot, v in sorted(per_slot.items())
        },
        "terminations": dict(sorted(terminations.items())),
        "collided_with": dict(sorted(collided.items())),
    }


# ---------------------------------------------------------------------------------------------- provenance
def git_commit(repo: str | Path | None = None) -> str:
    """``git rev-parse HEAD`` of the repository (``unknown`` if there is none); ``+dirty`` if files differ."""
    cwd = str(repo) if repo else str(Path(__file__).resolve().parent)
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    try:
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        dirty = ""
    return head + ("+dirty" if dirty else "")


def code_digest() -> dict:
    """sha256 over the source files that decide a run (world, expert, policy, benchmark), tracked or not.

    ``git rev-parse HEAD`` alone does not pin uncommitted work; this does.
    """
    import hashlib

    import gym_parking
    import lerobot_parkformer

    roots = [Path(gym_parking.__file__).parent, Path(lerobot_parkformer.__file__).parent]
    h = hashlib.sha256()
    n = 0
    for root in roots:
        for f in sorted(root.rglob("*.py")):
            h.update(str(f.relative_to(root.parent)).encode())
            h.update(f.read_bytes())
            n += 1
    return {"sha256": h.hexdigest(), "files": n, "roots": [r.name for r in roots]}


def machine_info() -> dict:
    info = {
        "platform": platform.platform(),
        "python": platform.python_version(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
    }
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    info["cpu_model"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        import torch

        info["torch"] = torch.__version__
        info["torch_threads"] = torch.get_num_threads()
        info["cuda"] = torch.cuda.get_device_name(0) if torch.cuda.is_available() else None
    except Exception:  # noqa: BLE001 - provenance only
        pass
    return info


# ---------------------------------------------------------------------------------------------- writers
def _fmt_rate(r: dict) -> str:
    lo, hi = r["ci95"]
    return f"{r['pct']:.2f} [{lo:.1f}, {hi:.1f}]"


def _fmt_mean(m: dict, digits: int = 2) -> str:
    return "-" if m["mean"] is None else f"{m['mean']:.{digits}f}"


def _fmt_opt(x: Any, fmt: str = ".1f") -> str:
    return "-" if x is None else format(x, fmt)


def _fmt_ms(x: float | None) -> str:
    if x is None:
        return "-"
    return f"{x:.0f}" if x >= 100 else f"{x:.3g}"


def write_json(table: dict, path: str | Path) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as f:
        json.dump(table, f, indent=2, default=_json_default)


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serializable: {type(o)}")


ROW_LABELS: tuple[tuple[str, str], ...] = (
    (
        "test_time_rule",
        "Rows with a test-time rule on top of the network (not the paper's end-to-end policy; `docs/policy.md`)",
    ),
    (
        "hand_made_inputs",
        "Rows whose network has a hand-made input the paper does not have (`docs/policy.md`)",
    ),
    (
        "decoding",
        "Rows decoded otherwise than the paper's greedy arg-max of the network alone (`docs/policy.md`)",
    ),
)
"""Row-record keys that mark a row as more than the paper's network decoded greedily, and the sentence that
introduces them under a table."""


def markdown_table(table: dict) -> str:
    """The table as Markdown: one block per scenario (as the paper's Table I), then the per-slot success."""
    lines: list[str] = []
    meta = table.get("meta", {})
    lines.append("# Closed-loop parking benchmark")
    lines.append("")
    lines.append(f"- command: `{meta.get('command', '')}`")
    lines.append(f"- git commit: `{meta.get('git_commit', 'unknown')}`")
    if meta.get("code_digest"):
        cd = meta["code_digest"]
        lines.append(
            f"- code digest (sha256 of {cd['files']} source files of {', '.join(cd['roots'])}): `{cd['sha256'][:16]}`"
        )
    lines.append(f"- date: {meta.get('date', '')}")
    m = meta.get("machine", {})
    lines.append(
        f"- machine: {m.get('cpu_model', m.get('processor', '?'))}, {m.get('cpu_count', '?')} cores, "
        f"torch {m.get('torch', '?')} ({m.get('torch_threads', '?')} threads), GPU {m.get('cuda') or 'none'}"
    )
    lines.append(f"- protocol: {meta.get('protocol_note', '')}")
    lines.append("")
    lines.append(
        "SR, strict SR (>= 95 % footprint overlap), CR and TR in % of runs with 95 % Wilson intervals; PE, OE and "
        "APT averaged over successful runs; latency = median time of one inference call (batch size in brackets)."
    )
    lines.append("")
    for scenario, sc in table["scenarios"].items():
        proto = sc["protocol"]
        lines.append(
            f"## {scenario} ({proto['n_runs']} runs: slots {proto['slots']}, {proto['n_start_poses']} start poses, "
            f"{proto['n_repetitions']} repetition{'s' if proto['n_repetitions'] != 1 else ''}, pedestrians on, timeout {proto['timeout_s']:.0f} s; "
            f"protocol digest `{proto['digest'][:16]}`)"
        )
        lines.append("")
        lines.append(
            "| row | SR (%) | PE (m) | OE (deg) | CR (%) | strict SR (%) | TR (%) | APT (s) | latency (ms) | "
            "checkpoint | training budget |"
        )
        lines.append("|---|---|---|---|---|---|---|---|---|---|---|")
        for row, rs in sc["rows"].items():
            s = rs["metrics"]
            lat = s["latency_ms"]
            bs = f" [{lat['batch_size']}]" if lat.get("batch_size") else ""
            lines.append(
                f"| {row} | {_fmt_rate(s['SR'])} | {_fmt_mean(s['PE_m'])} | {_fmt_mean(s['OE_deg'])} | "
                f"{_fmt_rate(s['CR'])} | {_fmt_rate(s['strict_SR'])} | {_fmt_rate(s['TR'])} | "
                f"{_fmt_mean(s['APT_s'], 1)} | {_fmt_ms(lat['median'])}{bs} | "
                f"{rs.get('checkpoint') or '-'} | {rs.get('training_budget') or '-'} |"
            )
        # Rows that are not the paper's end-to-end policy decoded greedily say so under the table.
        for key, sentence in ROW_LABELS:
            labelled = {row: rs[key] for row, rs in sc["rows"].items() if rs.get(key)}
            if labelled:
                lines.append("")
                lines.append(
                    sentence + ": " + "; ".join(f"{row}: `{what}`" for row, what in labelled.items()) + "."
                )
        lines.append("")
        lines.append("Per-slot success (successes / runs):")
        lines.append("")
        rows = list(sc["rows"])
        slots = sorted({int(k) for r in rows for k in sc["rows"][r]["metrics"]["per_slot"]})
        lines.append("| row | " + " | ".join(str(s) for s in slots) + " |")
        lines.append("|---|" + "---|" * len(slots))
        for row in rows:
            ps = sc["rows"][row]["metrics"]["per_slot"]
            cells = [f"{ps[str(s)]['k']}/{ps[str(s)]['n']}" if str(s) in ps else "-" for s in slots]
            lines.append(f"| {row} | " + " | ".join(cells) + " |")
        lines.append("")
        lines.append("Outcomes:")
        lines.append("")
        for row in rows:
            s = sc["rows"][row]["metrics"]
            coll = ", ".join(f"{k} {v}" for k, v in s["collided_with"].items()) or "none"
            term = ", ".join(f"{k} {v}" for k, v in s["terminations"].items())
            pv = sc["rows"][row].get("provenance") or {}
            when = ""
            if pv:
                when = (
                    f" (evaluated {pv.get('date', '?')}, commit `{str(pv.get('git_commit', '?'))[:12]}`, "
                    f"code `{(pv.get('code_digest') or {}).get('sha256', '?')[:12]}`)"
                )
                if pv.get("code_digest_after"):
                    when += " WARNING: the sources changed while this row ran"
            lines.append(f"- {row}: {term}; collisions with: {coll}{when}")
        lines.append("")
        lines.append(f"Seeds ({len(proto['seeds'])}): first {proto['seeds'][:6]} ... (all in table.json)")
        lines.append("")
    return "\n".join(lines) + "\n"


def write_markdown(table: dict, path: str | Path) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(markdown_table(table))
