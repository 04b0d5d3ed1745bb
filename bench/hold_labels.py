"""Where do a dataset's standing brake labels come from? The hold-label probe.

A policy that imitates the expert stalls where a standing car with the brake on looks like the expert's waits
(``bench/stall_probe.py``). This probe counts, over a recorded LeRobot dataset, the frames where the car stands
(|speed| below the vehicle's standstill speed) and the label holds (pedal <= 0) against those where it pulls away,
and splits the holds by kind, read from the frames alone:

- gear change: the label asks for the other gear than the one engaged;
- final standstill: the hold streak that ends the episode (the car waiting out the success hold in the slot);
- other: every other standing hold (pedestrian waits, and the expert's old two-step gear changes, whose first step
  still asks for the old gear), with the distance to the nearest pedestrian.

It also counts the moving frames whose label asks for the other gear than the engaged one (and those of them with
a throttle): the car cannot shift while it moves, so these labels drive it on in its gear. The expert alone gives
none; DAgger sets recorded before session 18 have them (``docs/expert.md``).

    HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home python bench/hold_labels.py lerobot_parkformer/parking_expert_bev

Prints a summary and writes JSON with ``--output``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from gym_parking.features import ACTION, OBS_PEDESTRIANS, OBS_STATE, STATE_NAMES
from gym_parking.pedestrians import nearest_pedestrian_distance
from gym_parking.vehicle import VehicleParams, gear_change_pending

STANDING_SPEED = VehicleParams().standstill_speed


def hold_label_stats(
    actions: np.ndarray, state: np.ndarray, pedestrians_now: np.ndarray, episode: np.ndarray
) -> dict[str, Any]:
    """Counts of standing frames by label kind.

    actions (N, 3) [throttle_brake, steer, reverse], state (N, 4) (``STATE_NAMES``), pedestrians_now (N, K, 7) the
    current pedestrian features (``PED_FEATURE_NAMES``), episode (N,) episode index, frames in episode order.
    """
    n = len(episode)
    if actions.shape != (n, 3) or state.shape[0] != n or pedestrians_now.shape[0] != n:
        raise ValueError(
            f"frames disagree: actions {actions.shape}, state {state.shape}, pedestrians {pedestrians_now.shape}"
        )
    speed = state[:, STATE_NAMES.index("speed")]
    gear = state[:, STATE_NAMES.index("gear")] > 0.5
    standing = np.abs(speed) < STANDING_SPEED
    hold = actions[:, 0] <= 0.0
    gear_change = (actions[:, 2] > 0.5) != gear
    sh = standing & hold
    # Standing hold streaks within an episode, as [first, last] frames; a streak that reaches its episode's last
    # frame is the final standstill (the car waiting out the success hold in the slot).
    same_ep_prev = np.r_[False, episode[1:] == episode[:-1]]
    same_ep_next = np.r_[same_ep_prev[1:], False]
    firsts = np.flatnonzero(sh & ~(np.r_[False, sh[:-1]] & same_ep_prev))
    lasts = np.flatnonzero(sh & ~(np.r_[sh[1:], False] & same_ep_next))
    is_final = ~same_ep_next[lasts]
    final = np.zeros(n, dtype=bool)
    for a, b in zip(firsts[is_final], lasts[is_final], strict=True):
        final[a : b + 1] = True
    other = sh & ~gear_change & ~final
    dist = nearest_pedestrian_distance(pedestrians_now[:, :, None, :])  # as a one-row history

    def near(sel: np.ndarray) -> dict[str, float]:
        d = dist[sel]
        if len(d) == 0:
            return {}
        return {f"pedestrian_within_{r}m": float((d < r).mean()) for r in (4, 8)} | {
            "no_pedestrian": float(np.isinf(d).mean())
        }

    lengths_a = (lasts - firsts + 1)[~is_final]  # streaks outside the final standstill, frames
    # A gear engages only at a standstill, so a label asking for the other gear while the car moves is executed
    # as a throttle (or brake) in the gear it is in; the expert driving alone never gives one (docs/expert.md).
    moving_other_gear = gear_change_pending(actions[:, 2], gear, speed, VehicleParams())
    return {
        "frames": int(n),
        "episodes": int(len(np.unique(episode))),
        "standing": int(standing.sum()),
        "standing_go": int((standing & ~hold).sum()),
        "standing_hold": int(sh.sum()),
        "hold_gear_change": int((sh & gear_change).sum()),
        "hold_final_standstill": int((sh & final).sum()),
        "hold_other": int(other.sum()),
        "hold_other_pedestrians": near(other),
        "go_pedestrians": near(standing & ~hold),
        "moving_other_gear": int(moving_other_gear.sum()),
        "moving_other_gear_throttle": int((moving_other_gear & ~hold).sum()),
        "streaks_outside_final": int(len(lengths_a)),
        "streak_length_counts_1_2_3to9_10plus": [
            int((lengths_a == 1).sum()),
            int((lengths_a == 2).sum()),
            int(((lengths_a >= 3) & (lengths_a < 10)).sum()),
            int((lengths_a >= 10).sum()),
        ],
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("repo_id", help="a LeRobot dataset in the local cache (HF_LEROBOT_HOME)")
    p.add_argument("--output", type=Path, help="write the result as JSON here")
    args = p.parse_args(argv)
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    hf = LeRobotDataset(args.repo_id).hf_dataset.with_format("numpy")
    stats = hold_label_stats(
        np.stack(hf[ACTION]),
        np.stack(hf[OBS_STATE]),
        np.stack(hf[OBS_PEDESTRIANS])[:, :, -1],
        np.asarray(hf["episode_index"]),
    )
    stats = {"repo_id": args.repo_id} | stats
    print(json.dumps(stats, indent=2))
    if args.output:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(json.dumps(stats, indent=2))


if __name__ == "__main__":
    main()
