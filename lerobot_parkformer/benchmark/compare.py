"""Two benchmark rows on the same protocol, compared run for run with Fisher's exact test.

The docs quote "SR 244 against 220 (p 0.09)": this module is the command behind such figures, so that anyone can
re-measure them from two ``table.json`` files written by ``parking-benchmark``.

    python -m lerobot_parkformer.benchmark.compare /tmp/bench_a/table.json:rowA /tmp/bench_b/table.json:rowB \
        [--scenario parallel] [--by-pose]

(``table.json.gz`` works too: the per-run tables kept under ``docs/results/`` are gzipped.) A side may pool
several rows of the same protocol, joined by ``+`` (``a1.json+a2.json``, for example two training seeds of one
arm): their runs are counted together, so each count is over 2 x 384 runs.

For each scenario both files hold (or ``--scenario``), it prints the counts of row A and row B over their runs and the
two-sided p of Fisher's exact test on the 2 x 2 table (A: k1 of n1, B: k2 of n2) for SR, strict SR, CR, TR, each
collision kind, each target slot's successes and, with ``--by-pose``, each (slot, start pose)'s successes. The two
rows must have run the same protocol (the same protocol digest, so the same seeds); a row name may be left out when
the file holds a single row. Nothing here corrects for the number of tests: a table of 20 p-values holds about one
below 0.05 by chance, which is why the docs quote the headline rates first.

The headline rates (SR, strict SR, CR, TR) also get a second p that respects how the protocol's runs are grouped
and paired ("cell p"). Fisher's test treats the runs as independent and unpaired, and they are neither: the
repetitions of one (slot, start pose) cell differ only in the pedestrians' seed, and a deterministic policy mostly
parks all of them or none (clustered runs: Fisher's p too small); and both rows drive the same seeds, so a cell that
is hard for one is mostly hard for the other (paired runs: Fisher's p too large). The cell test takes the cell as
the unit and pairs the two rows cell by cell: the statistic is the sum over cells of B's count minus A's, and its
null distribution is that of flipping the sign of each cell's difference at random (a paired sign-flip
permutation test), exact over every sign pattern when at most ``EXACT_CELLS`` cells differ, otherwise
``--cell-resamples`` random patterns (seeded by ``--bootstrap-seed``). Like Fisher's, it asks whether these two
checkpoints differ on this protocol; neither knows how much a second training seed of the same recipe would move.

Below the counts it prints the precision of the successes: PE (m) and OE (deg), each row's mean over its successful
runs and the difference B - A with a 95 % percentile bootstrap interval (``--resamples`` resamples of each row's
successes, drawn independently, seeded by ``--bootstrap-seed``): the paper's "target concat raises PE" is a claim
about this difference.

Every test above asks about these checkpoints, not their recipes: pooled over training seeds, the runs of one seed
are not independent of each other (a seed that freezes at a start pose freezes on all its repetitions), so the
run-level p of a pooled comparison is too small when seeds of one recipe spread more than binomial noise (they do:
session 29's three seeds of one fine-tune timed out 10.2, 3.1 and 9.6 % of 384 runs). When both sides pool at least
two rows, a last table takes each pooled row (each seed) as one value: its SR, strict SR, CR, TR (%), PE and OE,
each side's per-seed values and means, Welch's t test over the seeds (df by Welch-Satterthwaite) and the exact
permutation p over every split of the seeds into the two sides' sizes (whose smallest value is 2 / C(n_A + n_B,
n_A): 0.1 for three seeds against three). This is the test of a recipe against a recipe, and with a handful of seeds
it has little power: a difference it does not find is not shown to be absent.
"""

from __future__ import annotations

import argparse
import gzip
import itertools
import json
import math
from collections import defaultdict
from pathlib import Path

import numpy as np

from .metrics import RunRecord, strict_success, summarize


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
    # Tables "no more likely" up to a relative 1e-7, as R does, so that exact ties are not lost to rounding. In
    # integers throughout: the weights of pooled counts (several hundred runs a side) overflow a float.
    tail = sum(w for w in (weight(x) for x in range(lo, hi + 1)) if w * 10**7 <= observed * (10**7 + 1))
    return min(1.0, tail / denom)  # int / int is exact-then-rounded in Python, whatever the size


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


POOL_SEPARATOR = "+"


def load_pooled(spec: str) -> tuple[str, dict]:
    """``load_row`` for one spec or several joined by ``+``: the rows' runs pooled per scenario (the scenarios all
    of them hold). Raises ValueError when the pooled rows ran different protocols (their runs would not pair up
    with the other side's)."""
    if Path(spec).exists() or POOL_SEPARATOR not in spec:
        return load_row(spec)
    loaded = [load_row(part) for part in spec.split(POOL_SEPARATOR)]
    names = [name for name, _ in loaded]
    shared = [s for s in loaded[0][1] if all(s in scenarios for _, scenarios in loaded)]
    if not shared:
        raise ValueError(f"{spec}: the pooled rows share no scenario")
    out = {}
    for scenario in shared:
        entries = [scenarios[scenario] for _, scenarios in loaded]
        digests = {e["protocol"].get("digest") for e in entries}
        if len(digests) != 1:
            raise ValueError(
                f"{spec}: the pooled rows ran different {scenario} protocols (digests {sorted(digests)})"
            )
        runs = [run for e in entries for run in e["row"]["runs"]]
        # The members' own runs are kept for the seed-level test (``compare_seeds``): one member, one seed.
        members = [e["row"]["runs"] for e in entries]
        out[scenario] = {"protocol": entries[0]["protocol"], "row": {"runs": runs}, "members": members}
    return POOL_SEPARATOR.join(names), out


_EVENTS = {
    "SR": lambda r: r.success,
    "strict SR": strict_success,
    "CR": lambda r: r.collision,
    "TR": lambda r: r.timeout,
}
"""The per-run indicator of each headline rate (the definitions ``metrics.summarize`` counts), for the cell test."""

_HEADLINE = tuple(_EVENTS)


def _counts(records: list[RunRecord]) -> list[tuple[str, int, int]]:
    """Per-run records -> [(event, runs with it, runs it is counted over), ...].

    The headline rates, collision kinds and per-slot successes are ``metrics.summarize``'s own counts (so they are
    those of the row's ``table.md``); the per-(slot, start pose) successes are added here.
    """
    m = summarize(records)
    n = m["n_runs"]
    out = [
        (name, m[key]["k"], n) for name, key in zip(_HEADLINE, ("SR", "strict_SR", "CR", "TR"), strict=True)
    ]
    out += [(f"collision with {what}", k, n) for what, k in m["collided_with"].items()]
    out += [(f"slot {slot}", v["k"], v["n"]) for slot, v in m["per_slot"].items()]
    poses: dict[tuple[int, int], list[bool]] = defaultdict(list)
    for r in records:
        poses[(r.target_slot, r.start_pose_index)].append(r.success)
    out += [(f"slot {s} pose {i}", sum(v), len(v)) for (s, i), v in sorted(poses.items())]
    return out


EXACT_CELLS = 20
"""Up to this many cells with a nonzero difference the cell test enumerates all 2**n sign patterns."""


def cell_differences(records_a: list[RunRecord], records_b: list[RunRecord], what: str) -> np.ndarray:
    """Per (slot, start pose) cell: B's count of the headline event ``what`` minus A's, shape (cells,).

    Raises ValueError when a cell holds a different number of runs on the two sides (they would not pair up).
    """
    indicator = _EVENTS[what]
    counts: dict[tuple[int, int], list[int]] = defaultdict(lambda: [0, 0, 0, 0])  # k_a, n_a, k_b, n_b
    for side, records in ((0, records_a), (2, records_b)):
        for r in records:
            cell = counts[(r.target_slot, r.start_pose_index)]
            cell[side] += bool(indicator(r))
            cell[side + 1] += 1
    bad = [cell for cell, (_, n_a, _, n_b) in counts.items() if n_a != n_b]
    if bad:
        raise ValueError(f"cells {sorted(bad)[:5]} hold different numbers of runs on the two sides")
    return np.array([k_b - k_a for k_a, _, k_b, _ in counts.values()], dtype=np.int64)


def sign_flip_p(diffs: np.ndarray, resamples: int = 20000, seed: int = 0) -> float:
    """Two-sided p of the paired sign-flip test of ``diffs`` (one difference per cell, shape (cells,)).

    The statistic is ``|sum(diffs)|``; under the null (in each cell the two rows are exchangeable) every sign
    pattern of the cells' differences is equally likely. Cells with no difference do not change the statistic and
    are left out. Exact when at most ``EXACT_CELLS`` cells differ; otherwise ``resamples`` random patterns from
    ``numpy.random.default_rng(seed)``, p = (1 + hits) / (1 + resamples) (never zero).
    """
    d = diffs[diffs != 0]
    if d.size == 0:
        return 1.0
    observed = abs(int(d.sum()))
    if d.size <= EXACT_CELLS:
        patterns = (np.arange(2**d.size)[:, None] >> np.arange(d.size)) & 1  # (2**n, n) bits
        sums = np.abs(((2 * patterns - 1) * d).sum(axis=1))
        return float((sums >= observed).mean())
    if resamples < 1:
        raise ValueError(f"resamples must be >= 1, got {resamples}")
    signs = np.random.default_rng(seed).choice(np.array([-1, 1]), size=(resamples, d.size))
    hits = int((np.abs((signs * d).sum(axis=1)) >= observed).sum())
    return (1 + hits) / (1 + resamples)


def _display_order(what: str) -> tuple:
    """Headline rates, then collision kinds (alphabetical), then slots, then (slot, pose)s, numerically."""
    if what in _HEADLINE:
        return (0, _HEADLINE.index(what))
    if what.startswith("collision with "):
        return (1, what)
    return (3 if " pose " in what else 2, tuple(int(t) for t in what.split() if t.isdigit()))


def compare_scenario(
    a: dict, b: dict, by_pose: bool = False, resamples: int = 20000, seed: int = 0
) -> list[dict]:
    """Rows of the comparison of two ``load_row`` scenario entries: [{"what", "a", "b", "n", "p", "p_cells"}, ...].

    ``p`` is Fisher's over runs; ``p_cells`` the cell test's (``sign_flip_p``) for the headline rates, ``None`` for
    the other events (a slot's or a pose's runs are a handful of cells or one). ``n`` counts A's runs, ``n_b`` B's.

    The two sides may pool different numbers of rows (three training seeds against two, say): Fisher's test then
    compares the two pools' counts over their own run totals, and ``p_cells`` is ``None`` throughout, because the
    cell test swaps whole cells between the sides and needs as many runs per cell on each.

    Raises ValueError when the two rows ran different protocols (different seeds or run lists).
    """
    da, db = a["protocol"].get("digest"), b["protocol"].get("digest")
    if da != db:
        raise ValueError(f"the rows ran different protocols (digest {da} vs {db}): their runs do not pair up")
    runs_a, runs_b = a["row"]["runs"], b["row"]["runs"]
    # Parsed once a side: the footprint overlaps of the strict rate are computed once and cached on the records.
    records_a, records_b = ([RunRecord.from_dict(d) for d in runs] for runs in (runs_a, runs_b))
    paired = len(runs_a) == len(runs_b)
    ca, cb = _counts(records_a), _counts(records_b)
    sizes_a, sizes_b = {what: n for what, _, n in ca}, {what: n for what, _, n in cb}
    # An event one side never counts (a collision kind) is counted over all of that side's runs.
    sizes_a = {what: sizes_a.get(what, len(runs_a)) for what in {**sizes_a, **sizes_b}}
    sizes_b = {what: sizes_b.get(what, len(runs_b)) for what in sizes_a}
    ka, kb = {what: k for what, k, _ in ca}, {what: k for what, k, _ in cb}
    events = sorted(set(ka) | set(kb), key=_display_order)
    out = []
    for what in events:
        if " pose " in what and not by_pose:
            continue
        x, y, n_a, n_b = ka.get(what, 0), kb.get(what, 0), sizes_a[what], sizes_b[what]
        p_cells = (
            sign_flip_p(cell_differences(records_a, records_b, what), resamples, seed)
            if paired and what in _EVENTS
            else None
        )
        out.append(
            {
                "what": what,
                "a": x,
                "b": y,
                "n": n_a,
                "n_b": n_b,
                "p": fisher_exact_two_sided(x, n_a, y, n_b),
                "p_cells": p_cells,
            }
        )
    return out


ERRORS = (("PE (m)", "position_error"), ("OE (deg)", "orientation_error"))
"""The precision figures compared over successes: (label, ``RunRecord`` field)."""


def compare_errors(a: dict, b: dict, resamples: int = 4000, seed: int = 0) -> list[dict]:
    """PE and OE of two ``load_row`` scenario entries over their successes, B - A with a bootstrap interval.

    Returns [{"what", "a", "b", "diff", "ci95", "n_a", "n_b"}, ...]: the means over each row's successful runs, their
    difference B - A, and its 95 % percentile interval over ``resamples`` resamples (with replacement) of each row's
    successes, drawn independently with ``numpy.random.default_rng(seed)``. A row without a success gives ``None``
    for its mean, the difference and the interval.
    """
    if resamples < 1:
        raise ValueError(f"resamples must be >= 1, got {resamples}")
    rng = np.random.default_rng(seed)
    out = []
    for label, field in ERRORS:
        xa, xb = (
            np.array([d[field] for d in row["row"]["runs"] if d.get("success")], dtype=float)
            for row in (a, b)
        )
        entry: dict = {"what": label, "n_a": int(xa.size), "n_b": int(xb.size)}
        entry["a"] = float(xa.mean()) if xa.size else None
        entry["b"] = float(xb.mean()) if xb.size else None
        if xa.size and xb.size:
            ma = xa[rng.integers(0, xa.size, size=(resamples, xa.size))].mean(axis=1)
            mb = xb[rng.integers(0, xb.size, size=(resamples, xb.size))].mean(axis=1)
            lo, hi = np.percentile(mb - ma, [2.5, 97.5])
            entry["diff"], entry["ci95"] = entry["b"] - entry["a"], [float(lo), float(hi)]
        else:
            entry["diff"], entry["ci95"] = None, None
        out.append(entry)
    return out


def _betacf(a: float, b: float, x: float) -> float:
    """Continued fraction of the incomplete beta function (modified Lentz evaluation), for ``incomplete_beta``."""
    tiny, eps = 1e-300, 1e-15

    def guard(v: float) -> float:
        return tiny if abs(v) < tiny else v

    c, d = 1.0, 1.0 / guard(1.0 - (a + b) * x / (a + 1.0))
    h = d
    for m in range(1, 1000):
        for numerator in (
            m * (b - m) * x / ((a + 2 * m - 1.0) * (a + 2 * m)),  # even step
            -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1.0)),  # odd step
        ):
            d = 1.0 / guard(1.0 + numerator * d)
            c = guard(1.0 + numerator / c)
            h *= d * c
        if abs(d * c - 1.0) < eps:
            return h
    raise ArithmeticError(f"incomplete beta continued fraction did not converge (a={a}, b={b}, x={x})")


def incomplete_beta(a: float, b: float, x: float) -> float:
    """Regularized incomplete beta function I_x(a, b) for a, b > 0 and 0 <= x <= 1 (SciPy's ``betainc``)."""
    if not (a > 0 and b > 0 and 0.0 <= x <= 1.0):
        raise ValueError(f"incomplete_beta needs a, b > 0 and 0 <= x <= 1, got a={a}, b={b}, x={x}")
    if x in (0.0, 1.0):
        return x
    front = math.exp(
        math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    )
    # The fraction converges fast on the side of the mean a / (a + b); the other side goes through the symmetry
    # I_x(a, b) = 1 - I_{1-x}(b, a).
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def student_t_two_sided_p(t: float, df: float) -> float:
    """P(|T| >= |t|) for Student's t with ``df`` (> 0, not necessarily whole) degrees of freedom."""
    if not df > 0:
        raise ValueError(f"degrees of freedom must be > 0, got {df}")
    return incomplete_beta(df / 2.0, 0.5, df / (df + t * t))


def welch_t_test(xa: list[float], xb: list[float]) -> tuple[float | None, float | None, float | None]:
    """Welch's unequal-variance t test of two samples (at least two values each): (t, df, two-sided p).

    t = (mean B - mean A) / sqrt(var A / n_A + var B / n_B) with sample variances, df by Welch-Satterthwaite.
    When both samples have no spread the test is undefined and (None, None, None) is returned.
    """
    if len(xa) < 2 or len(xb) < 2:
        raise ValueError(f"Welch's test needs at least two values a side, got {len(xa)} and {len(xb)}")
    a, b = np.asarray(xa, dtype=float), np.asarray(xb, dtype=float)
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    if va + vb == 0.0:
        return None, None, None
    t = float((b.mean() - a.mean()) / math.sqrt(va + vb))
    df = float((va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1)))
    return t, df, student_t_two_sided_p(t, df)


def label_permutation_p(xa: list[float], xb: list[float]) -> float:
    """Exact two-sided p of the permutation test of the difference of means over every split of the pooled values
    into groups of A's and B's sizes (each member, a training seed, is the unit).

    The smallest p it can give is 2 / C(n_A + n_B, n_A) for the two most extreme splits: 0.1 for three seeds a side,
    so three seeds against three can never reach p < 0.05 on this test.
    """
    values = np.asarray([*xa, *xb], dtype=float)
    n, k = values.size, len(xa)
    if k < 1 or n - k < 1:
        raise ValueError("the permutation test needs at least one value a side")
    observed = abs(float(np.mean(xb)) - float(np.mean(xa)))
    # The sum of the values put on A's side, for every split; B's side holds the rest.
    sums_a = np.array([values[list(split)].sum() for split in itertools.combinations(range(n), k)])
    stats = np.abs((values.sum() - sums_a) / (n - k) - sums_a / k)
    return float(np.mean(stats >= observed - 1e-12))


def member_figures(runs: list[dict]) -> dict[str, float | None]:
    """One member's (a training seed's) headline rates in % and its PE / OE means over successes (None when it has
    no success): the values the seed-level test compares."""
    records = [RunRecord.from_dict(d) for d in runs]
    out: dict[str, float | None] = {
        what: 100.0 * sum(bool(event(r)) for r in records) / len(records) for what, event in _EVENTS.items()
    }
    for label, field in ERRORS:
        xs = [d[field] for d in runs if d.get("success")]
        out[label] = float(np.mean(xs)) if xs else None
    return out


def compare_seeds(a: dict, b: dict) -> list[dict]:
    """The seed-level comparison of two ``load_pooled`` scenario entries: each pooled row (each training seed) is
    one value, so the spread between seeds of a recipe enters the test, which the run-level tests leave out.

    Returns [{"what", "a", "b", "mean_a", "mean_b", "t", "df", "p_welch", "p_permutation"}, ...] for SR, strict SR,
    CR, TR (in %), PE and OE, with each side's per-member values; empty when either side has fewer than two members
    (no spread to estimate). A figure some member lacks (PE / OE of a member without a success) gets None tests.
    """
    members_a, members_b = a.get("members", [a["row"]["runs"]]), b.get("members", [b["row"]["runs"]])
    if len(members_a) < 2 or len(members_b) < 2:
        return []
    fa, fb = [member_figures(m) for m in members_a], [member_figures(m) for m in members_b]
    out = []
    for what in (*_HEADLINE, *(label for label, _ in ERRORS)):
        xa, xb = [f[what] for f in fa], [f[what] for f in fb]
        entry: dict = {"what": what, "a": xa, "b": xb}
        if any(x is None for x in (*xa, *xb)):
            entry.update(mean_a=None, mean_b=None, t=None, df=None, p_welch=None, p_permutation=None)
        else:
            t, df, p = welch_t_test(xa, xb)
            entry.update(
                mean_a=float(np.mean(xa)),
                mean_b=float(np.mean(xb)),
                t=t,
                df=df,
                p_welch=p,
                p_permutation=label_permutation_p(xa, xb),
            )
        out.append(entry)
    return out


def seeds_markdown(name_a: str, name_b: str, rows: list[dict]) -> str:
    lines = [
        f"| seed level (one value per pooled row) | {name_a} | {name_b} | mean A | mean B | Welch p (df) "
        "| permutation p |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        digits = 2 if r["what"] in _HEADLINE else 3
        per = [" / ".join("-" if x is None else f"{x:.{digits}f}" for x in r[side]) for side in ("a", "b")]
        means = ["-" if r[k] is None else f"{r[k]:.{digits}f}" for k in ("mean_a", "mean_b")]
        welch = "-" if r["p_welch"] is None else f"{r['p_welch']:.2g} ({r['df']:.1f})"
        perm = "-" if r["p_permutation"] is None else f"{r['p_permutation']:.2g}"
        lines.append(f"| {r['what']} | {per[0]} | {per[1]} | {means[0]} | {means[1]} | {welch} | {perm} |")
    return "\n".join(lines) + "\n"


def _fmt(x: float | None, sign: str = "") -> str:
    """Three decimals (``sign="+"``: signed), or "-" for a missing figure."""
    return "-" if x is None else f"{x:{sign}.3f}"


def errors_markdown(name_a: str, name_b: str, rows: list[dict]) -> str:
    lines = [
        f"| over successes | {name_a} | {name_b} | B - A | 95 % bootstrap interval |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        ci = "-" if r["ci95"] is None else f"[{_fmt(r['ci95'][0], '+')}, {_fmt(r['ci95'][1], '+')}]"
        lines.append(f"| {r['what']} | {_fmt(r['a'])} | {_fmt(r['b'])} | {_fmt(r['diff'], '+')} | {ci} |")
    return "\n".join(lines) + "\n"


def _of(row: dict) -> str:
    """The "of" column: the runs counted, or A's / B's where the sides pool different numbers of rows."""
    return str(row["n"]) if row["n_b"] == row["n"] else f"{row['n']} / {row['n_b']}"


def markdown(name_a: str, name_b: str, scenario: str, rows: list[dict]) -> str:
    lines = [
        f"### {scenario}: {name_a} against {name_b}",
        "",
        f"| runs counted | {name_a} | {name_b} | of | Fisher p (two-sided) | cell p (two-sided) |",
        "|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {r['what']} | {r['a']} | {r['b']} | {_of(r)} | {r['p']:.2g} | "
        f"{'-' if r.get('p_cells') is None else format(r['p_cells'], '.2g')} |"
        for r in rows
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("a", help="first row: path/to/table.json[:ROW], or several joined by + (pooled)")
    p.add_argument("b", help="second row: path/to/table.json[:ROW], or several joined by + (pooled)")
    p.add_argument("--scenario", action="append", help="only this scenario (repeatable); default: all shared")
    p.add_argument("--by-pose", action="store_true", help="also each (slot, start pose)'s successes")
    p.add_argument("--json", type=Path, help="also write the comparison here")
    p.add_argument(
        "--resamples", type=int, default=4000, help="bootstrap resamples for PE / OE (default 4000)"
    )
    p.add_argument(
        "--cell-resamples",
        type=int,
        default=20000,
        help=f"random sign patterns of the cell test when more than {EXACT_CELLS} cells differ (default 20000)",
    )
    p.add_argument(
        "--bootstrap-seed", type=int, default=0, help="seed of the bootstrap and cell test (default 0)"
    )
    args = p.parse_args(argv)
    try:
        name_a, a = load_pooled(args.a)
        name_b, b = load_pooled(args.b)
        if name_a == name_b:
            name_a, name_b = f"{name_a} (A)", f"{name_b} (B)"
        shared = [s for s in a if s in b]
        scenarios = args.scenario or shared
        missing = [s for s in scenarios if s not in shared]
        if missing or not scenarios:
            raise ValueError(
                f"scenario(s) {missing or scenarios} not in both rows (A: {list(a)}, B: {list(b)})"
            )
        result = {
            s: compare_scenario(a[s], b[s], args.by_pose, args.cell_resamples, args.bootstrap_seed)
            for s in scenarios
        }
        errors = {s: compare_errors(a[s], b[s], args.resamples, args.bootstrap_seed) for s in scenarios}
        seeds = {s: compare_seeds(a[s], b[s]) for s in scenarios}
    except ValueError as exc:
        raise SystemExit(f"error: {exc}") from None
    for s, rows in result.items():
        print(markdown(name_a, name_b, s, rows))
        print(errors_markdown(name_a, name_b, errors[s]))
        if seeds[s]:
            print(seeds_markdown(name_a, name_b, seeds[s]))
    if args.json:
        payload = {"a": args.a, "b": args.b, "scenarios": result, "errors": errors, "seeds": seeds}
        args.json.write_text(json.dumps(payload, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
