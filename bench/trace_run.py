"""Print one protocol run step by step: the car's pose, speed, the policy's executed control and the expert's label.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/trace_run.py \\
        lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --scenario parallel --run 296 --every 5

``--run`` indexes ``make_runs(scenario)`` (order: slot, start pose, repetition; street slot 5 pose 5 repetition 0
is 296). The policy drives alone while the expert labels every step from the policy's own states: the loop of
``bench/labelled_rollouts.py``. Controls are [throttle/brake, steer, reverse]. ``--rules`` also names, on each
printed step, the test-time rules of the checkpoint's config that changed the network's control there (``guard``,
``resume``, ``brake``: the obstacle brake, ``hold``: the park hold), and the network's own control before them.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

RULE_METHODS = {
    "guard": ("guard", 0),
    "_guard_resume": ("resume", 1),
    "_obstacle_slow": ("slow", 0),
    "_obstacle_brake": ("brake", 0),
    "_park_hold": ("hold", 0),
}
"""``ParkformerPolicy`` methods that apply a test-time rule to a selected control: the name ``--rules`` prints and
where the control is among the arguments after the batch."""


def _log_rules() -> list[tuple[np.ndarray | None, list[str]]]:
    """Wrap ``ParkformerPolicy.select_action`` and the rule methods so that every call of the first appends (the
    control before the first rule, the names of the rules that changed row 0's control) to the returned list."""
    import torch

    from lerobot_parkformer.modeling_parkformer import ParkformerPolicy

    log: list[tuple[np.ndarray | None, list[str]]] = []
    select = ParkformerPolicy.select_action

    def select_action(self, batch, **kwargs):  # noqa: ANN001, ANN003, ANN202
        log.append((None, []))
        return select(self, batch, **kwargs)

    def wrapped(method, name, at):  # noqa: ANN001, ANN202
        def rule(self, batch, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
            action = args[at]
            out = method(self, batch, *args, **kwargs)
            new = out[0] if isinstance(out, tuple) else out
            if log:
                before, names = log[-1]
                if before is None:
                    log[-1] = (action[0].detach().cpu().numpy().copy(), names)
                if not torch.equal(new[0], action[0]):
                    names.append(name)
            return out

        return rule

    ParkformerPolicy.select_action = select_action
    for attr, (name, at) in RULE_METHODS.items():
        setattr(ParkformerPolicy, attr, wrapped(getattr(ParkformerPolicy, attr), name, at))
    return log


def drive_run(checkpoint: Path, scenario: str, index: int) -> tuple[Any, float]:
    """Protocol run ``index`` of ``scenario`` driven by ``checkpoint`` alone, the expert labelling every step
    (``labelled_rollouts.labelled_runs``): (its ``LabelledRun``, the env's fps). A bad index exits with the range."""
    from labelled_rollouts import labelled_runs

    from lerobot_parkformer.benchmark.protocol import make_runs
    from lerobot_parkformer.benchmark.runner import env_config_for

    n_runs = len(make_runs(scenario))
    if not 0 <= index < n_runs:
        raise SystemExit(f"--run must be in 0..{n_runs - 1} for {scenario}, got {index}")
    fps = env_config_for(checkpoint, scenario).fps
    return next(labelled_runs(checkpoint, scenario, every=n_runs, offset=index)), fps


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """The one-run selection ``drive_run`` reads: ``checkpoint``, ``--scenario`` and ``--run``."""
    parser.add_argument("checkpoint", type=Path)
    parser.add_argument("--scenario", choices=("perpendicular", "parallel"), default="parallel")
    parser.add_argument("--run", type=int, required=True, help="index into the protocol's run list")


def trace(checkpoint: Path, scenario: str, index: int, every: int, rules: bool = False) -> None:
    """Drive run ``index`` and print every ``every``-th step, then the termination (with ``rules``, the rules that
    changed each printed control)."""
    log = _log_rules() if rules else None
    lr, fps = drive_run(checkpoint, scenario, index)
    run = lr.run
    print(
        f"run {index}: slot {run.target_slot}, start pose {run.start_pose_index} {run.start_pose}, "
        f"repetition {run.repetition}, seed {run.seed}"
    )
    for step in range(0, len(lr.action), every):
        (x, y, yaw), action, label = lr.pose[step], lr.action[step], lr.label[step]
        print(
            f"t {step / fps:4.1f} s  pose ({x:6.2f}, {y:5.2f}, {np.degrees(yaw):6.1f} deg)  "
            f"v {lr.speed[step]:+5.2f}  policy [{action[0]:+.2f} {action[1]:+.2f} {action[2]:.0f}]  "
            f"expert [{label[0]:+.2f} {label[1]:+.2f} {label[2]:.0f}]" + _rules_text(log, step)
        )
    print(f"end: {lr.termination} {lr.info.get('collided_with') or ''} after {len(lr.action)} steps")


def _rules_text(log: list[tuple[np.ndarray | None, list[str]]] | None, step: int) -> str:
    """``--rules``' text for one step: the network's control and the rules that changed it, or nothing."""
    if log is None or step >= len(log) or not log[step][1]:
        return ""
    net, names = log[step]
    return f"  net [{net[0]:+.2f} {net[1]:+.2f} {net[2]:.0f}] <- {'+'.join(names)}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_run_arguments(p)
    p.add_argument("--every", type=int, default=5, help="print every n-th step (5 = 0.5 s)")
    p.add_argument("--rules", action="store_true", help="name the test-time rules that changed each control")
    args = p.parse_args()
    trace(args.checkpoint, args.scenario, args.run, args.every, args.rules)


if __name__ == "__main__":
    main()
