"""How often do DAgger labels ask for a gear change while the car still moves? The gear-label probe.

The car engages a requested gear only at a standstill, so a label "other gear, throttle" on a moving car is
executed as a throttle in the gear it is in. The expert driving alone never gives one; when a DAgger policy drives
on where the expert shifts, the tracker is already on its next segment, and before session 18 it labelled those
frames with the other gear and a throttle (``docs/expert.md``). This probe drives DAgger episodes (the checkpoint
drives, the expert labels every frame and executes a random share of the steps, as ``parking-dataset record
--dagger``) with ``ExpertConfig.brake_before_shift`` on (today's labels) or off (the old ones) and counts those
frames and the episodes' endings, per scenario: the lot from slot-ahead starts (session 16's round), the street
from the world's starts.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/gear_labels.py \\
        lerobot_parkformer/pretrained/parkformer_bev_ahead_cpu --episodes 40 --old

Prints one line per scenario and writes JSON with ``--output``.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from gym_parking.features import ACTION, OBS_STATE, STATE_NAMES
from gym_parking.vehicle import VehicleParams, gear_change_pending

# (scenario, recorder options, first seed): the lot as session 16's slot-ahead round, the street as session 18's.
ROUNDS: tuple[tuple[str, dict[str, Any], int], ...] = (
    ("perpendicular", {"start_side": "ahead", "start_distance": (6.5, 8.5)}, 33000),
    ("parallel", {}, 35000),
)


def moving_other_gear_throttle(actions: np.ndarray, state: np.ndarray) -> int:
    """Frames of one episode whose label asks for a throttle in the other gear than the engaged one while the car
    moves. actions (N, 3) [throttle_brake, steer, reverse], state (N, 4) (``STATE_NAMES``)."""
    pending = gear_change_pending(
        actions[:, 2],
        state[:, STATE_NAMES.index("gear")],
        state[:, STATE_NAMES.index("speed")],
        VehicleParams(),
    )
    return int((pending & (actions[:, 0] > 0.0)).sum())


def probe(checkpoint: str, episodes: int, share: float, old_labels: bool) -> dict[str, Any]:
    from parking_dataset.drivers import make_driver
    from parking_dataset.episode import make_env, rollout
    from parking_dataset.settings import QualityFilter, RecordSettings

    keep_all = QualityFilter(max_position_error=1e9, max_orientation_error_deg=1e9, require_success=False)
    out: dict[str, Any] = {}
    for scenario, options, first_seed in ROUNDS:
        settings = RecordSettings(
            episodes=1,
            scenarios=(scenario,),
            bev=True,
            cameras=False,
            driver="dagger",
            dagger_policy=checkpoint,
            dagger_expert_share=share,
            quality=keep_all,
            **options,
        )
        env = make_env(scenario, settings)
        driver = make_driver("dagger", checkpoint, share)
        driver.expert.config = replace(driver.expert.config, brake_before_shift=not old_labels)
        frames, flagged, endings = 0, 0, Counter()
        for k in range(episodes):
            rec = rollout(env, driver, seed=first_seed + k, settings=settings)
            actions = np.stack([f[ACTION] for f in rec.frames])
            state = np.stack([f[OBS_STATE] for f in rec.frames])
            frames += len(actions)
            flagged += moving_other_gear_throttle(actions, state)
            endings[str(rec.outcome.termination)] += 1
        env.close()
        out[scenario] = {
            "episodes": episodes,
            "first_seed": first_seed,
            "frames": frames,
            "moving_other_gear_throttle": flagged,
            "share": flagged / max(frames, 1),
            "endings": dict(endings),
        }
    return out


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", help="a pretrained_model folder (the DAgger driver)")
    p.add_argument("--episodes", type=int, default=40, help="episodes per scenario")
    p.add_argument("--expert-share", type=float, default=0.3, help="share of steps the expert executes")
    p.add_argument("--old", action="store_true", help="the labels before session 18 (brake_before_shift off)")
    p.add_argument("--output", type=Path, help="write the result as JSON here")
    args = p.parse_args(argv)
    result = {"checkpoint": args.checkpoint, "old_labels": args.old, "expert_share": args.expert_share}
    result |= probe(args.checkpoint, args.episodes, args.expert_share, args.old)
    for scenario, _, _ in ROUNDS:
        r = result[scenario]
        print(
            f"{scenario}: {r['episodes']} episodes, {r['frames']} frames, moving other-gear throttle "
            f"{r['moving_other_gear_throttle']} ({100 * r['share']:.2f} %), endings {r['endings']}"
        )
    if args.output:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
