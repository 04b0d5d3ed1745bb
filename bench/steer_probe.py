"""How far the decoded steer falls short of the lock: one protocol run step by step with the network's first steer
distribution beside the executed control and the expert's label (session 58).

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/steer_probe.py /tmp/pf_smvcgohml --scenario parallel \\
        --run 283 --from-s 1.5 --to-s 4

Per printed step: the pose, speed, the policy's executed control, the expert's label, then the arg-max and the
expected value (mean) of the network's steer distribution for the step it executes, and its probability of either
full lock. The distribution is the network's alone given its own arg-max first pedal (as ``decoding="steer_mean"``
decodes it): the mirror ensemble and ensemble members are not mixed in (on the street the shipped stack's ensemble
is off). ``--run`` indexes ``make_runs(scenario)`` as in ``bench/trace_run.py``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def _log_steer() -> list[tuple[float, float, float, float]]:
    """Wrap ``ParkformerPolicy.select_action`` so that every call appends row 0's first-step steer distribution
    summary (arg-max, mean, P(+1), P(-1)) to the returned list; the executed action is unchanged."""
    import torch

    from lerobot_parkformer.modeling_parkformer import ParkformerPolicy

    log: list[tuple[float, float, float, float]] = []
    select = ParkformerPolicy.select_action

    @torch.no_grad()
    def select_action(self, batch, **kwargs):  # noqa: ANN001, ANN003, ANN202
        model, tok = self.model, self.model.tokenizer
        memory, _ = self.encode(batch)
        bos = torch.full((memory.shape[0], 1), tok.bos_id, dtype=torch.long, device=memory.device)
        pedal = model.decoder(bos, memory)[:, 0].masked_fill(~tok.allowed[0], float("-inf")).argmax(-1)
        lo, hi = tok.id_range(1)
        logits = model.decoder(torch.cat([bos, pedal[:, None]], dim=1), memory)[:, 1, lo:hi]
        probs = torch.softmax(logits[0].float(), dim=-1)
        values = tok.axis_values(1).to(probs)
        log.append(
            (
                values[probs.argmax()].item(),
                (probs @ values).item(),
                probs[-1].item(),
                probs[0].item(),
            )
        )
        return select(self, batch, **kwargs)

    ParkformerPolicy.select_action = select_action
    return log


def probe(checkpoint: Path, scenario: str, index: int, from_s: float, to_s: float) -> None:
    """Drive run ``index`` and print the steps between ``from_s`` and ``to_s`` seconds, then the termination."""
    from trace_run import drive_run

    log = _log_steer()
    lr, fps = drive_run(checkpoint, scenario, index)
    run = lr.run
    print(f"run {index}: slot {run.target_slot}, start pose {run.start_pose_index} {run.start_pose}")
    for step in range(len(lr.action)):
        if not from_s <= step / fps <= to_s or step >= len(log):
            continue
        (x, y, yaw), action, label = lr.pose[step], lr.action[step], lr.label[step]
        arg, mean, p_left, p_right = log[step]
        print(
            f"t {step / fps:4.1f} s  pose ({x:6.2f}, {y:5.2f}, {np.degrees(yaw):6.1f} deg)  v {lr.speed[step]:+5.2f}  "
            f"policy [{action[0]:+.2f} {action[1]:+.2f}]  expert [{label[0]:+.2f} {label[1]:+.2f}]  "
            f"steer arg-max {arg:+.3f} mean {mean:+.3f} P(+1) {p_left:.2f} P(-1) {p_right:.2f}"
        )
    print(f"end: {lr.termination} {lr.info.get('collided_with') or ''} after {len(lr.action)} steps")


def main() -> None:
    from trace_run import add_run_arguments

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_run_arguments(p)
    p.add_argument("--from-s", type=float, default=0.0, help="first printed time, s")
    p.add_argument("--to-s", type=float, default=30.0, help="last printed time, s")
    args = p.parse_args()
    probe(args.checkpoint, args.scenario, args.run, args.from_s, args.to_s)


if __name__ == "__main__":
    main()
