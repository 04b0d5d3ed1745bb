"""What the brake-onset weight up-weights: each onset frame of an expert set, by what follows it."""

import sys

import numpy as np
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from gym_parking.action_bins import DEFAULT_ACTION_BINS
from lerobot_parkformer.configuration_parkformer import ParkformerConfig

# The onset rule's thresholds are the policy config's defaults (ParkformerConfig._sample_weights reads the same).
CFG = ParkformerConfig.__dataclass_fields__
STANDSTILL, DECEL, RADIUS = (
    CFG[k].default for k in ("standstill_speed", "brake_onset_decel", "yield_radius_m")
)

repo = sys.argv[1]
ds = LeRobotDataset(repo, video_backend="pyav")
hf = ds.hf_dataset.with_format("numpy")
state = np.stack(hf["observation.state"]).astype(np.float64)  # (N, 4) speed, accel, steer, gear
action = np.stack(hf["action"]).astype(np.float64)  # (N, 3) pedal, steer, reverse
peds = np.stack(hf["observation.pedestrians"]).astype(np.float64)  # (N, K, H, 7)
ep = np.asarray(hf["episode_index"]).astype(int)
full_brake = action[:, 0] <= min(DEFAULT_ACTION_BINS.throttle_brake) + 1e-6
speed, accel = state[:, 0], state[:, 1]
moving = np.abs(speed) >= STANDSTILL
braking_already = -accel * np.sign(speed) >= DECEL
onset = full_brake & moving & ~braking_already
now = peds[:, :, -1]
dist = np.linalg.norm(now[..., :2], axis=-1)
near = ((now[..., -1] > 0.5) & (dist < RADIUS)).any(axis=1)
n = len(ep)
last = np.r_[ep[1:] != ep[:-1], True]
kinds = {
    "gear change follows (< 3 s)": 0,
    "final stop (episode ends < 3 s)": 0,
    "walker within 6 m": 0,
    "other": 0,
}
idx = np.flatnonzero(onset)
for i in idx:
    j_end = i
    while not last[j_end] and j_end - i < 30:
        j_end += 1
    window = slice(i, j_end + 1)
    same_ep_end = last[i : j_end + 1].any()
    if (action[window, 2] != action[i, 2]).any():
        kinds["gear change follows (< 3 s)"] += 1
    elif same_ep_end:
        kinds["final stop (episode ends < 3 s)"] += 1
    elif near[i]:
        kinds["walker within 6 m"] += 1
    else:
        kinds["other"] += 1
print(repo, "frames", n, "onsets", len(idx), f"({100 * len(idx) / n:.1f} %)")
for k, v in kinds.items():
    print(f"  {k:35s} {v:6d} ({100 * v / max(len(idx), 1):.1f} %)")
print("  of all onsets, walker within 6 m:", int(near[idx].sum()))
