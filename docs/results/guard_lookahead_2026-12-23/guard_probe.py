"""Would a shorter look-ahead have let the pedestrian guard's held cars go? Session 48's probe behind addendum 53.

Each given street run is driven by the checkpoint (its own rules on, the expert labelling, as in
``bench/trace_run.py``). On every step where the guard holds the car of row 0 and the car stands, the guard's arc
test is run again at look-aheads of 0, 1, 2, 3, 4 and 6 m (the expert's 6 m is the guard's own, so that column
equals the standing held steps), and once more on the arc of the decoded steer instead of the wheel's angle. It
prints, per run, how many of those steps each variant still finds a walker on. From the repo root, venv active:

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 PYTHONPATH=bench python docs/results/guard_lookahead_2026-12-23/guard_probe.py \\
        /tmp/pf_smdgoh 2,16,38,63,128,130,144,163,197,209,215,245,272,292,294,331

(the run indices of smdgoh's 16 street timeouts; ``/tmp/pf_smdgoh`` is session 47's checkpoint copy, see
``docs/benchmark.md``, "Results (session 47)"). Session 48's output: ``guard_probe_smdgoh.txt``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from gym_parking.expert.controller import YieldConfig
from gym_parking.features import OBS_PEDESTRIANS
from gym_parking.vehicle import VehicleParams
from lerobot_parkformer.guard import arc_hazards
from lerobot_parkformer.modeling_parkformer import STEER_STATE_INDEX, ParkformerPolicy

LOOKAHEADS_M = (0.0, 1.0, 2.0, 3.0, 4.0, 6.0)
"""The look-aheads tried (0 checks the pose the car stands at only)."""


def _record_held_steps(records: list[dict]) -> None:
    """Wrap ``ParkformerPolicy.guard`` so that every step where it holds row 0 appends the variants' verdicts."""
    guard = ParkformerPolicy.guard
    params = VehicleParams()

    def recording_guard(self, batch, actions):  # noqa: ANN001, ANN202
        out, held = guard(self, batch, actions)
        if bool(held[0]):
            speed = self._raw_state_entry(batch, 0, "guard_probe")[:1].double().numpy()
            wheel = self._raw_state_entry(batch, STEER_STATE_INDEX, "guard_probe")[:1].double().numpy()
            peds = batch[OBS_PEDESTRIANS][:1].double().numpy()
            reverse = np.array([bool(actions[0, 2] > 0.5)])
            margin = self.config.pedestrian_guard_margin_m
            verdict = {"standing": bool(abs(speed[0]) < params.standstill_speed)}
            for length in LOOKAHEADS_M:
                # A look-ahead of 0 is a path of the one pose the car stands at.
                cfg = YieldConfig(margin=margin, lookahead=max(length, 1e-6))
                verdict[length] = bool(arc_hazards(peds, speed, wheel, reverse, params, cfg)[0])
            decoded = np.array([float(actions[0, 1]) * params.max_steer])
            verdict["decoded"] = bool(
                arc_hazards(peds, speed, decoded, reverse, params, YieldConfig(margin=margin))[0]
            )
            records.append(verdict)
        return out, held

    ParkformerPolicy.guard = recording_guard


def main() -> None:
    from labelled_rollouts import labelled_runs

    checkpoint, indices = Path(sys.argv[1]), [int(i) for i in sys.argv[2].split(",")]
    records: list[dict] = []
    _record_held_steps(records)
    for index in indices:
        records.clear()
        lr = next(labelled_runs(checkpoint, "parallel", every=384, offset=index))
        standing = [r for r in records if r["standing"]]
        line = f"run {index}: {lr.termination} held {len(records)} (standing {len(standing)})"
        line += "".join(f" | L{length:g} haz {sum(r[length] for r in standing)}" for length in LOOKAHEADS_M)
        print(line + f" | dec haz {sum(r['decoded'] for r in standing)}", flush=True)


if __name__ == "__main__":
    main()
