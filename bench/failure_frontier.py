"""How each measured network fails: pedestrian hits against timeouts, over every benchmark table kept in the repo.

Sessions 6-36 tried many recipes against the lot's pedestrian hits; each one that lowered the hits raised the
timeouts. This script puts every full-protocol table under ``docs/results`` (or the files given) on one picture:
for each network, the share of runs that end in a pedestrian hit (x) against the share that time out (y), with the
lines of equal "hit + timeout" share drawn through the chosen reference row. A recipe that frees the car without
hitting walkers would sit below the reference's line; one that trades one failure for the other sits on it.

    python bench/failure_frontier.py --scenario perpendicular --reference s26c \\
        --output-dir docs/results/go_weight_pilot_2026-12-21

Writes ``frontier_<scenario>.md`` (one line per network, sorted by hits + timeouts) and ``frontier_<scenario>.png``.
Rows are only read from tables of the full protocol (``quick`` false, the protocol digest shared by the most
tables); a row measured in several files (a re-run) appears once per file, named ``folder/row``.
"""

from __future__ import annotations

import argparse
import collections
import glob
from pathlib import Path
from typing import Any

from lerobot_parkformer.benchmark.compare import load_row
from lerobot_parkformer.benchmark.viz import scatter_plot


def failure_split(runs: list[dict[str, Any]]) -> dict[str, float]:
    """Per-run records (a table's ``runs``) -> shares of runs in % (success, pedestrian_hit, other_collision,
    timeout) and ``n``. A run that hits a pedestrian and something else counts as a pedestrian hit."""
    if not runs:
        raise ValueError("no runs: a benchmark row needs at least one run")
    n = len(runs)
    ped = sum(1 for r in runs if r["collision"] and "pedestrian" in r.get("collided_with", []))
    other = sum(1 for r in runs if r["collision"]) - ped
    return {
        "n": n,
        "success": 100.0 * sum(1 for r in runs if r["success"]) / n,
        "pedestrian_hit": 100.0 * ped / n,
        "other_collision": 100.0 * other / n,
        "timeout": 100.0 * sum(1 for r in runs if r["timeout"]) / n,
    }


def collect(paths: list[str], scenario: str) -> list[dict[str, Any]]:
    """Load each table's row for ``scenario``; keep those of the full protocol most tables share."""
    rows = []
    for path in sorted(paths):
        name, scenarios = load_row(path)
        entry = scenarios.get(scenario)
        if entry is None or entry["protocol"].get("quick"):
            continue
        rows.append(
            {
                "name": f"{Path(path).parent.name}/{name}",
                "row": name,
                "digest": entry["protocol"].get("digest"),
                **failure_split(entry["row"]["runs"]),
            }
        )
    if not rows:
        raise ValueError(f"no full-protocol {scenario} row in {len(paths)} table(s)")
    digest, _ = collections.Counter(r["digest"] for r in rows).most_common(1)[0]
    return [r for r in rows if r["digest"] == digest]


def markdown(rows: list[dict[str, Any]], scenario: str, reference: dict[str, Any] | None) -> str:
    lines = [
        f"# Pedestrian hits against timeouts, {scenario}, full protocol ({len(rows)} tables)",
        "",
        "Shares of each network's runs (%); sorted by hits + timeouts."
        + (f" Reference: `{reference['name']}`." if reference else ""),
        "",
        "| table / row | runs | SR | pedestrian hits | other collisions | timeouts | hits + timeouts |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: (r["pedestrian_hit"] + r["timeout"], r["name"])):
        lines.append(
            f"| {r['name']} | {r['n']} | {r['success']:.2f} | {r['pedestrian_hit']:.2f} | "
            f"{r['other_collision']:.2f} | {r['timeout']:.2f} | {r['pedestrian_hit'] + r['timeout']:.2f} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(
        "tables", nargs="*", help="table.json(.gz) files (default: docs/results/*/table_*.json.gz)"
    )
    p.add_argument("--scenario", default="perpendicular", choices=["perpendicular", "parallel"])
    p.add_argument(
        "--reference", default=None, help="row name whose hits + timeouts line is drawn (e.g. s26c)"
    )
    p.add_argument("--label", nargs="*", default=[], help="row names to label on the picture")
    p.add_argument("--output-dir", type=Path, required=True)
    args = p.parse_args(argv)
    paths = args.tables or glob.glob("docs/results/*/table_*.json.gz")
    rows = collect(paths, args.scenario)
    reference = None
    if args.reference:
        matches = [r for r in rows if r["row"] == args.reference]
        if not matches:
            p.error(f"--reference {args.reference!r} is not a row of the tables read")
        reference = matches[0]
    args.output_dir.mkdir(parents=True, exist_ok=True)
    md = markdown(rows, args.scenario, reference)
    (args.output_dir / f"frontier_{args.scenario}.md").write_text(md)
    level = reference["pedestrian_hit"] + reference["timeout"] if reference else None
    scatter_plot(
        [(r["pedestrian_hit"], r["timeout"], r["row"] if r["row"] in args.label else "") for r in rows],
        title=f"{args.scenario}: pedestrian hits against timeouts ({len(rows)} rows)",
        path=args.output_dir / f"frontier_{args.scenario}.png",
        xlabel="pedestrian hits (% of runs)",
        ylabel="timeouts (% of runs)",
        diagonal=level,
    )
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
