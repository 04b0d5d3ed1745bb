"""The shared set-up of the re-run diagnostics (``guard_holds.py``, ``pullaway_hits.py``).

Both take ``CKPT A_TABLE B_TABLE --scenario S [--limit N] --json OUT`` and re-run, with checkpoint CKPT, the runs of
the two stored tables that a diagnostic's own selection picks.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import torch
from paired import load

from lerobot_parkformer.benchmark.protocol import Run, make_runs
from lerobot_parkformer.benchmark.runner import LoadedPolicy, load_policy


def rerun_setup(
    select: Callable[[dict, dict], bool],
) -> tuple[argparse.Namespace, dict[int, dict], dict[int, dict], list[Run], LoadedPolicy]:
    """Parse the command line; -> (args, A's runs by seed, B's runs by seed, the selected runs, the loaded CKPT).

    ``select(a_run, b_run)`` picks a seed; at most ``--limit`` seeds are kept, in A's order."""
    ap = argparse.ArgumentParser()
    ap.add_argument("ckpt")
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--scenario", default="perpendicular")
    ap.add_argument("--limit", type=int, default=32)
    ap.add_argument("--json", required=True)
    args = ap.parse_args()
    torch.set_num_threads(1)
    a, b = load(args.a), load(args.b)
    seeds = [s for s in a if select(a[s], b[s])][: args.limit]
    runs = [r for r in make_runs(args.scenario) if r.seed in seeds]
    return args, a, b, runs, load_policy(args.ckpt, args.scenario)
