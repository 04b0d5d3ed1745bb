"""The closed-loop parking benchmark: fixed protocol, metrics (the paper's Table I), runners and pictures.

``python -m lerobot_parkformer.benchmark --help``; see docs/benchmark.md.
"""

from .metrics import RunRecord, footprint_overlap, summarize, wilson_interval
from .protocol import Run, make_runs, runs_digest

__all__ = [
    "Run",
    "RunRecord",
    "footprint_overlap",
    "make_runs",
    "runs_digest",
    "summarize",
    "wilson_interval",
]
