"""Two benchmark rows on the same protocol, compared run for run with Fisher's exact test.

The docs quote "SR 244 against 220 (p 0.09)": this module is the command behind such figures, so that anyone can
re-measure them from two ``table.json`` files written by ``parking-benchmark``.

    python -m lerobot_parkformer.benchmark.compare /tmp/bench_a/table.json:rowA /tmp/bench_b/table.json:rowB \
        [--scenario parallel] [--by-pose]

(``table.json.gz`` works too: the per-run tables kept under ``docs/results/`` are gzipped.)

For each scenario both files hold (or ``--scenario``), it prints the counts of row A and row B over their runs and the
two-sided p of Fisher's exact test on the 2 x 2 table (A: k1 of n1, B: k2 of n2) for SR, strict SR, CR, TR, each
collision kind, each target slot's successes and, with ``--by-pose``, each (slot, start pose)'s successes. The two
rows must have run the same protocol (the same protocol digest, so the same seeds); a row name may be left out when
the file holds a single row. Nothing here corrects for the number of tests: a table of 20 p-values holds about one
below 0.05 by chance, which is why the docs quote the headline rates first.
"""

from __future__ import annotations

import argparse
import gzip
import json
import math
from collections import Counter
from pathlib import Path

from .metrics import STRICT_OVERLAP, RunRecord, record_overlap


def fisher_exact_two_sided(k1: int, n1: int, k2: int, n2: int) -> float:
    """Two-sided p of Fisher's exact test for k1 successes of n1 against k2 of n2.

    The p is the total hypergeometric probability (margins fixed) of every table no more likely than the observed
    one, the usual definition (R's ``fisher.test``, SciPy's ``fisher_exact``). Exact integer arithmetic.
    """
    for k, n, name in ((k1, n1, "first"), (k2, n2, "second")):
        if n < 0 or not 0 <= k <= n:
            raise ValueError(f"{name} count must satisfy 0 <= k <= n, got k={k}, n={n}")
    total, hits = n1 + n2, k1 + k2
    denom = math.comb(total, hits)
    if denom == 0:
        return 1.0

    def weight(x: int) -> int:  # numerator of P(first count = x)
        return math.comb(n1, x) * math.comb(n2, hits - x)

    observed = weight(k1)
    lo, hi = max(0, hits - n2), min(hits, n1)
    # Tables "no more likely" up to a relative 1e-7, as R does, so that exact ties are not lost to rounding.
    tail = sum(w for w in (weight(x) for x in range(lo, hi + 1)) if w <= observed * (1 + 1e-7))
    return min(1.0, tail / denom)


def load_row(spec: str) -> tuple[str, dict]:
    """``path/table.json[:ROW]`` (or a gzipped ``table.json.gz``) -> (row name, {scenario: {"protocol": .., "row": ..}}).

    Raises ValueError naming the problem: a missing file, a file that is not a benchmark table, an unknown row, or
    a row left unnamed in a file that holds several.
    """
    path_s, _, row = spec.rpartition(":") if not Path(spec).exists() and ":" in spec else (spec, "", "")
    path = Path(path_s)
    if not path.is_file():
        raise ValueError(f"{spec}: no such file {path}")
    try:
        raw = gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()
        table = json.loads(raw)
    except (OSError, EOFError) as exc:  # a truncated or non-gzip ".gz"
        raise ValueError(f"{path}: not a readable gzip file ({exc})") from exc
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from exc
    scenarios = table.get("scenarios") if isinstance(table, dict) else None
    if not isinstance(scenarios, dict) or not scenarios:
        raise ValueError(f"{path}: not a parking-benchmark table.json (no 'scenarios')")
    names = sorted({name for sc in scenarios.values() for name in sc.get("rows", {})})
    if not row:
        if len(names) != 1:
            raise ValueError(f"{path} holds rows {names}: name one as {path}:ROW")
        row = names[0]
    out = {}
    for scenario, sc in scenarios.items():
        entry = sc.get("rows", {}).get(row)
        if entry is not None:
            if "runs" not in entry:
                raise ValueError(f"{path}: row {row!r} in {scenario} has no per-run records ('runs')")
            out[scenario] = {"protocol": sc["protocol"], "row": entry}
    if not out:
        raise ValueError(f"{path}: no row {row!r} (rows: {names})")
    return row, out


def _outcomes(runs: list[dict]) -> dict[str, Counter]:
    """Per-run records -> counters of the events compared (each a count of runs)."""
    headline: Counter = Counter()
    collided: Counter = Counter()
    slot: Counter = Counter()
    pose: Counter = Counter()
    for d in runs:
        r = RunRecord.from_dict(d)
        headline["SR"] += r.success
        headline["strict SR"] += r.success and record_overlap(r) >= STRICT_OVERLAP
        headline["CR"] += r.collision
        headline["TR"] += r.timeout
        if r.collision:
            for what in set(r.collided_with or ["unknown"]):
                collided[f"collision with {what}"] += 1
        slot[f"slot {r.target_slot}"] += r.success
        pose[f"slot {r.target_slot} pose {r.start_pose_index}"] += r.success
    return {"headline": headline, "collided": collided, "slot": slot, "pose": pose}


def _group_sizes(runs: list[dict]) -> dict[str, int]:
    n: Counter = Counter()
    for d in runs:
        n[f"slot {d['target_slot']}"] += 1
        n[f"slot {d['target_slot']} pose {d['start_pose_index']}"] += 1
    return dict(n)


def compare_scenario(a: dict, b: dict, by_pose: bool = False) -> list[dict]:
    """Rows of the comparison of two ``load_row`` scenario entries: [{"what", "a", "b", "n", "p"}, ...].

    Raises ValueError when the two rows ran different protocols (different seeds or run lists).
    """
    da, db = a["protocol"].get("digest"), b["protocol"].get("digest")
    if da != db:
        raise ValueError(f"the rows ran different protocols (digest {da} vs {db}): their runs do not pair up")
    runs_a, runs_b = a["row"]["runs"], b["row"]["runs"]
    if len(runs_a) != len(runs_b):
        raise ValueError(f"the rows hold {len(runs_a)} and {len(runs_b)} runs of the same protocol")
    n = len(runs_a)
    oa, ob = _outcomes(runs_a), _outcomes(runs_b)
    sizes = _group_sizes(runs_a)
    groups = ["headline", "collided", "slot"] + (["pose"] if by_pose else [])
    out = []
    for g in groups:
        keys = list(oa[g]) + [k for k in ob[g] if k not in oa[g]]
        if g == "headline":
            keys = ["SR", "strict SR", "CR", "TR"]
        elif g != "collided":
            keys = sorted(keys, key=lambda s: [int(t) for t in s.split() if t.isdigit()])
        else:
            keys = sorted(keys)
        for k in keys:
            size = sizes.get(k, n)
            ka, kb = int(oa[g][k]), int(ob[g][k])
            out.append(
                {"what": k, "a": ka, "b": kb, "n": size, "p": fisher_exact_two_sided(ka, size, kb, size)}
            )
    return out


def markdown(name_a: str, name_b: str, scenario: str, rows: list[dict]) -> str:
    lines = [
        f"### {scenario}: {name_a} against {name_b}",
        "",
        f"| runs counted | {name_a} | {name_b} | of | Fisher p (two-sided) |",
        "|---|---|---|---|---|",
    ]
    lines += [f"| {r['what']} | {r['a']} | {r['b']} | {r['n']} | {r['p']:.2g} |" for r in rows]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("a", help="first row: path/to/table.json[:ROW]")
    p.add_argument("b", help="second row: path/to/table.json[:ROW]")
    p.add_argument("--scenario", action="append", help="only this scenario (repeatable); default: all shared")
    p.add_argument("--by-pose", action="store_true", help="also each (slot, start pose)'s successes")
    p.add_argument("--json", type=Path, help="also write the comparison here")
    args = p.parse_args(argv)
    try:
        name_a, a = load_row(args.a)
        name_b, b = load_row(args.b)
        if name_a == name_b:
            name_a, name_b = f"{name_a} (A)", f"{name_b} (B)"
        shared = [s for s in a if s in b]
        scenarios = args.scenario or shared
        missing = [s for s in scenarios if s not in shared]
        if missing or not scenarios:
            raise ValueError(
                f"scenario(s) {missing or scenarios} not in both rows (A: {list(a)}, B: {list(b)})"
            )
        result = {s: compare_scenario(a[s], b[s], args.by_pose) for s in scenarios}
    except ValueError as exc:
        raise SystemExit(f"error: {exc}") from None
    for s, rows in result.items():
        print(markdown(name_a, name_b, s, rows))
    if args.json:
        args.json.write_text(json.dumps({"a": args.a, "b": args.b, "scenarios": result}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
