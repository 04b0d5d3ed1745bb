"""Table II at the control's recipe as one picture: each row's seed-level means, both scenarios.

    python docs/results/table2_control_2026-12-22/plot_table2.py [--output table2_seeds.png]

Reads the committed per-run tables (the control's four seeds and the two seeds of each ablation row), computes
every figure with ``lerobot_parkformer.benchmark.compare.member_figures`` (the function the seed-level test uses),
averages the seeds of each row and draws them with the benchmark's own bar chart. PE is drawn in millimetres so it
shares the 0-100 axis with the rates.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lerobot_parkformer.benchmark.compare import load_row, member_figures
from lerobot_parkformer.benchmark.viz import bar_plot

HERE = Path(__file__).resolve().parent
RESULTS = HERE.parent
ROWS: dict[str, list[str]] = {
    "ParkFormer": [
        str(RESULTS / "full_aggregate_2026-12-20" / "table_s26c_{}.json.gz"),
        *(
            str(RESULTS / "control_seeds_2026-12-21" / f"table_{s}_{{}}.json.gz")
            for s in ("c30b", "c30c", "c30d")
        ),
    ],
    "w/o pedestrian": [str(HERE / f"table_np{x}_{{}}.json.gz") for x in "ab"],
    "target concat": [str(HERE / f"table_tc{x}_{{}}.json.gz") for x in "ab"],
    "E2E style": [str(HERE / f"table_e2e{x}_{{}}.json.gz") for x in "ab"],
}
METRICS = ("SR", "CR", "TR", "PE (m)")
SCENARIOS = {"perpendicular": "lot", "parallel": "street"}


def seed_means(scenario: str) -> dict[str, dict[str, float]]:
    """{row label: {metric: mean over the row's seeds}} for one scenario (PE in mm)."""
    out = {}
    for label, patterns in ROWS.items():
        seeds = []
        for pattern in patterns:
            _, entry = load_row(pattern.format(scenario))
            seeds.append(member_figures(entry[scenario]["row"]["runs"]))
        means = {m: sum(s[m] for s in seeds) / len(seeds) for m in METRICS}
        means["PE (m)"] *= 1000.0
        out[label] = means
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=HERE / "table2_seeds.png")
    args = parser.parse_args()
    groups: list[str] = []
    series: dict[str, list[float]] = {label: [] for label in ROWS}
    for scenario, name in SCENARIOS.items():
        means = seed_means(scenario)
        for metric in METRICS:
            groups.append(f"{name} {'PE mm' if metric.startswith('PE') else metric}")
            for label in ROWS:
                series[label].append(means[label][metric])
    bar_plot(
        groups,
        series,
        "Table II, control recipe: seed means (ParkFormer 4 seeds, others 2)",
        args.output,
        "% / mm",
    )
    for label, values in series.items():
        print(label, " ".join(f"{g}={v:.2f}" for g, v in zip(groups, values, strict=True)))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
