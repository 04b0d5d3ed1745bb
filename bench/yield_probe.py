"""Does a ParkFormer checkpoint yield to pedestrians, and does it look at them at all? Two probes.

``frames``: on frames of a recorded dataset, the policy's first predicted pedal (one decoded step) with the real
inputs, with the pedestrians removed (history zeroed, the BEV's pedestrian bit cleared) and with the ego
acceleration set to its dataset mean (a normalized 0). Frame groups: yield onsets (the first full-brake frame of a
hold, moving, a pedestrian within ``--radius``), sustained yields, moving frames near a pedestrian that do not brake,
and brakes with no pedestrian near. A policy that uses the pedestrians brakes less on the yield groups without them.
Two more groups (session 35) are the standing frames after the car has moved: the label pulls away, or it holds; on
the first, the policy's brake share is how often it stalls where the expert's label leaves.

``closed-loop``: protocol runs with the policy driving alone while the expert labels every step (the DAgger driver,
expert share 0). For every run that ends on a pedestrian, how many of its last ``--window`` steps the expert's
pedestrian guard said hold and how many of them the policy braked.

    HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home python bench/yield_probe.py frames \\
        lerobot_parkformer/pretrained/parkformer_bev_dagger4_cpu --repo-id lerobot_parkformer/parking_expert_bev
    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/yield_probe.py closed-loop \\
        lerobot_parkformer/pretrained/parkformer_bev_dagger4_cpu --scenario perpendicular --every 2

Both print a small table and write JSON with ``--output``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from gym_parking.action_bins import DEFAULT_ACTION_BINS
from gym_parking.pedestrians import nearest_pedestrian_distance

BRAKE = min(DEFAULT_ACTION_BINS.axis_values()[0]) + 1e-6
"""A pedal at or below this is a full brake: the lowest throttle/brake bin (as the policy's loss weights test it)."""
MOVING_SPEED = 0.3
"""|speed| (m/s) above which a frame counts as moving for the frame groups."""


# ---------------------------------------------------------------------------------------------- frames probe
def frame_groups(
    actions: np.ndarray, state: np.ndarray, pedestrians: np.ndarray, episode: np.ndarray, radius: float
) -> dict[str, np.ndarray]:
    """Boolean masks over dataset frames: the groups the frames probe compares.

    actions (N, 3), state (N, 4), pedestrians (N, K, H, 7), episode (N,) -> name -> (N,) bool.
    """
    near = nearest_pedestrian_distance(pedestrians) < radius
    brake = actions[:, 0] <= BRAKE
    moving = np.abs(state[:, 0]) > MOVING_SPEED
    same_episode = np.r_[False, episode[1:] == episode[:-1]]
    onset = brake & ~np.r_[False, brake[:-1]] & same_episode
    return {
        "yield onset (first brake frame, moving, pedestrian near)": onset & near & moving,
        "yield (brake, moving, pedestrian near)": brake & moving & near,
        "no brake (moving, pedestrian near)": ~brake & moving & near,
        "brake onset, no pedestrian near (moving)": onset & ~near & moving,
    }


def standing_groups(actions: np.ndarray, state: np.ndarray, episode: np.ndarray) -> dict[str, np.ndarray]:
    """Boolean masks over dataset frames where the car stands after it has moved in its episode (the stalls of
    ``bench/stall_probe.py`` in the data): the label pulls away, or it holds. A start still standing is in neither.

    actions (N, 3), state (N, 4), episode (N,) -> name -> (N,) bool.
    """
    from gym_parking.vehicle import VehicleParams

    speed = np.abs(state[:, 0])
    standing = speed < VehicleParams().standstill_speed
    brake = actions[:, 0] <= BRAKE
    # The car has moved by this frame of its episode (frames are stored episode after episode): the count of
    # moving frames so far exceeds the count before the episode's first frame.
    moving_so_far = np.cumsum(speed > MOVING_SPEED)
    first = np.flatnonzero(np.r_[True, episode[1:] != episode[:-1]])
    before = (moving_so_far - (speed > MOVING_SPEED))[first]
    moved = moving_so_far > np.repeat(before, np.diff(np.r_[first, len(speed)]))
    return {
        "standing after moving, the label pulls away": standing & moved & ~brake,
        "standing after moving, the label holds": standing & moved & brake,
    }


def dataset_batch(ds: Any, idx: np.ndarray, extra_keys: tuple[str, ...] = ()) -> dict[str, Any]:
    """The policy inputs of dataset frames ``idx`` as one unprocessed batch: state, goal, walkers, BEV (and any
    ``extra_keys`` of the same frames, e.g. the action) stacked along a new first axis, and an empty task per frame
    (what the preprocessor expects)."""
    import torch

    from gym_parking.features import OBS_BEV, OBS_GOAL, OBS_PEDESTRIANS, OBS_STATE

    items = [ds[int(i)] for i in idx]
    batch: dict[str, Any] = {
        k: torch.stack([it[k] for it in items])
        for k in (OBS_STATE, OBS_GOAL, OBS_PEDESTRIANS, OBS_BEV, *extra_keys)
    }
    batch["task"] = [""] * len(items)
    return batch


def frames_probe(args: argparse.Namespace) -> dict[str, Any]:
    import torch
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from gym_parking.features import OBS_BEV, OBS_PEDESTRIANS, OBS_STATE
    from gym_parking.rig import BEV_CLASSES
    from lerobot_parkformer.benchmark.runner import load_policy

    torch.set_num_threads(args.threads)
    ds = LeRobotDataset(args.repo_id)
    hf = ds.hf_dataset.with_format("numpy")
    actions, state, episode = np.stack(hf["action"]), np.stack(hf[OBS_STATE]), np.asarray(hf["episode_index"])
    groups = frame_groups(actions, state, np.stack(hf[OBS_PEDESTRIANS]), episode, args.radius)
    groups |= standing_groups(actions, state, episode)
    lp = load_policy(args.checkpoint, "perpendicular", device="cpu")
    model = lp.policy.model
    keep_bits = 255 ^ (1 << BEV_CLASSES.index("pedestrian"))

    variants = ("inputs", "no pedestrians", "no acceleration")

    def first_pedals(idx: np.ndarray) -> dict[str, np.ndarray]:
        """The first decoded pedal (len(idx),) of each input variant, the frames loaded once."""
        raw = dataset_batch(ds, idx)
        out = {}
        for variant in variants:
            batch = dict(raw)
            if variant == "no pedestrians":
                batch[OBS_PEDESTRIANS] = torch.zeros_like(raw[OBS_PEDESTRIANS])
                batch[OBS_BEV] = raw[OBS_BEV] & keep_bits
            batch = lp.preprocessor(batch)
            if variant == "no acceleration":
                batch[OBS_STATE][:, 1] = 0.0  # the normalized dataset mean
            with torch.inference_mode():
                memory, _ = lp.policy.encode(batch)
                out[variant] = model.generate(memory, 1)[:, 0, 0].numpy()
        return out

    rng = np.random.default_rng(args.seed)
    out: dict[str, Any] = {
        "checkpoint": str(args.checkpoint),
        "repo_id": args.repo_id,
        "radius_m": args.radius,
    }
    rows = []
    for name, mask in groups.items():
        pool = np.flatnonzero(mask)
        idx = np.sort(rng.choice(pool, size=min(args.samples, len(pool)), replace=False))
        row: dict[str, Any] = {"group": name, "frames_in_dataset": int(len(pool)), "sampled": int(len(idx))}
        chunks = [first_pedals(c) for c in np.array_split(idx, max(1, len(idx) // 64))]
        for variant in variants:
            pedal = np.concatenate([c[variant] for c in chunks])
            row[f"brake % ({variant})"] = round(100.0 * float(np.mean(pedal <= BRAKE)), 1)
        rows.append(row)
    out["frames_total"] = len(ds)
    out["groups"] = rows
    print(f"{len(ds)} frames of {args.repo_id}; predicted full brake, % of sampled frames:")
    print(
        "| group | in data | sampled | inputs | no pedestrians | no acceleration |\n|---|---|---|---|---|---|"
    )
    for r in rows:
        print(
            f"| {r['group']} | {r['frames_in_dataset']} | {r['sampled']} | {r['brake % (inputs)']} | "
            f"{r['brake % (no pedestrians)']} | {r['brake % (no acceleration)']} |"
        )
    return out


# ----------------------------------------------------------------------------------------- closed-loop probe
def closed_loop_probe(args: argparse.Namespace) -> dict[str, Any]:
    from labelled_rollouts import labelled_runs

    outcomes: dict[str, int] = {}
    hits = []
    n_runs = 0
    t0 = time.perf_counter()
    for lr in labelled_runs(args.checkpoint, args.scenario, args.quick, args.every, args.offset):
        n_runs += 1
        term = lr.termination
        outcomes[term] = outcomes.get(term, 0) + 1
        if term == "collision" and any("pedestrian" in c for c in lr.info.get("collided_with", [])):
            policy_brake = lr.action[:, 0] <= BRAKE
            g = lr.guard[-args.window :]
            b = policy_brake[-args.window :]
            # How long before the collision the expert's guard first said hold (within the run).
            held_steps = np.flatnonzero(lr.guard)
            lead = (len(lr.guard) - held_steps[0]) if len(held_steps) else 0
            hits.append(
                {
                    "seed": lr.run.seed,
                    "target_slot": lr.run.target_slot,
                    "steps": len(lr.guard),
                    "guard_steps_in_window": int(g.sum()),
                    "policy_brake_when_guard": int((g & b).sum()),
                    "first_guard_steps_before_collision": int(lead),
                }
            )
    n_guarded = sum(1 for h in hits if h["guard_steps_in_window"] >= 10)
    n_ignored = sum(
        1
        for h in hits
        if h["guard_steps_in_window"] and h["policy_brake_when_guard"] <= 0.2 * h["guard_steps_in_window"]
    )
    out = {
        "checkpoint": str(args.checkpoint),
        "scenario": args.scenario,
        "runs": n_runs,
        "outcomes": outcomes,
        "pedestrian_collisions": len(hits),
        "guard_held_10_steps_or_more": n_guarded,
        "policy_braked_at_most_20pct_of_guard_steps": n_ignored,
        "window_steps": args.window,
        "wall_s": round(time.perf_counter() - t0, 1),
        "collisions": hits,
    }
    print(
        f"{args.scenario}: {n_runs} runs {outcomes}; {len(hits)} end on a pedestrian; in {n_guarded} of them the "
        f"expert's guard said hold for >= 10 of the last {args.window} steps (1 s); in {n_ignored} the policy braked "
        f"on at most 20 % of the guard's hold steps."
    )
    return out


def main(argv: list[str] | None = None) -> None:
    from labelled_rollouts import add_run_arguments

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="probe", required=True)
    f = sub.add_parser("frames", help="predictions on dataset frames with and without pedestrians")
    f.add_argument("checkpoint", type=Path)
    f.add_argument("--repo-id", default="lerobot_parkformer/parking_expert_bev")
    f.add_argument("--radius", type=float, default=6.0, help="pedestrian distance counted as near, m")
    f.add_argument("--samples", type=int, default=256, help="frames sampled per group")
    f.add_argument("--seed", type=int, default=0)
    f.add_argument("--threads", type=int, default=2)
    c = sub.add_parser(
        "closed-loop", help="pedestrian collisions with the expert labelling the policy's states"
    )
    c.add_argument("checkpoint", type=Path)
    add_run_arguments(c)
    c.add_argument("--window", type=int, default=20, help="steps before the collision inspected")
    for q in (f, c):
        q.add_argument("--output", type=Path, help="write the result as JSON here")
    args = p.parse_args(argv)
    result = frames_probe(args) if args.probe == "frames" else closed_loop_probe(args)
    if args.output:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
