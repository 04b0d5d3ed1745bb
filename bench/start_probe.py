"""How does a ParkFormer checkpoint choose its manoeuvre on the street? A probe on an episode's first frames.

Every recorded street episode is replayed from its seed (the scene only: ``ParkingEnv.reset``) and put in a group by
where it starts: ``beside_ahead`` (the start x lies over a planter that closes the lane ahead of the target: the
held-out slot 5's geometry), ``beside_behind`` and ``open``. For the episodes starting ``--min-offset`` m or more
ahead of the slot, the probe feeds the policy the recorded frames 0, 2, 4 and 8 (one decoded step, greedy) and counts
how often its steer agrees with the expert's label (within 0.3 of the [-1, 1] range) and its gear is the label's.
Then it feeds frame 0 with some ``observation.state`` entries taken from frame 1 (the car has not moved yet, but
the wheel has started to turn and the gear is engaged) to show which inputs decide the first steer.

    HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1 python bench/start_probe.py \\
        lerobot_parkformer/pretrained/parkformer_bev_dagger5_cpu --repo-id lerobot_parkformer/parking_expert_lane_bev

Needs the street set recorded with ``--lane-end-prob`` (``docs/dataset.md``); ``--lane-end-prob`` here must be the
recording's (its ``meta/info.json`` settings say it).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from gym_parking.features import STATE_NAMES

FRAMES = (0, 2, 4, 8)
"""Frames (from the episode's first) the agreement is measured on."""
SWAPS = ((3,), (2, 3), (0, 1, 2), (0, 1, 2, 3))
"""``observation.state`` entries of frame 0 replaced by frame 1's, one probe each."""


def start_group(scene: Any, start_x: float) -> str:
    """``beside_ahead`` / ``beside_behind`` / ``open``: whether a street start lies beside a lane-closing planter.

    scene: a ``gym_parking.layout.Scene``; start_x: the ego centre's x (world frame) at the start.
    """
    from gym_parking.layout import PLANTER_COLOUR

    beside = [
        b
        for b in scene.boxes
        if tuple(b.color) == tuple(PLANTER_COLOUR) and abs(b.x - start_x) < b.length / 2
    ]
    if any(b.x > scene.target.x for b in beside):
        return "beside_ahead"
    return "beside_behind" if beside else "open"


def group_episodes(root: Path, lane_end_prob: float) -> dict[str, list[tuple[int, float]]]:
    """group -> [(episode index, start offset ahead of the slot centre in m)] for the street episodes."""
    from gym_parking.env import ParkingEnv

    meta = json.loads((root / "meta" / "parking_episodes.json").read_text())["episodes"]
    env = ParkingEnv(
        scenario="parallel",
        render_mode=None,
        use_cameras=False,
        bev=False,
        slot_split="train",
        layout_kwargs={"par_lane_end_prob": lane_end_prob},
    )
    groups: dict[str, list[tuple[int, float]]] = {"beside_ahead": [], "beside_behind": [], "open": []}
    for e in meta:
        if e["scenario"] != "parallel":
            continue
        env.reset(seed=e["seed"])
        if env.scene.target.index != e["target_slot"]:
            raise ValueError(
                f"episode {e['episode_index']}: seed {e['seed']} gives slot {env.scene.target.index}, the "
                f"recording says {e['target_slot']}: is --lane-end-prob the recording's?"
            )
        x = float(e["start_pose"][0])
        groups[start_group(env.scene, x)].append((int(e["episode_index"]), x - env.scene.target.x))
    return groups


def main(argv: list[str] | None = None) -> int:
    import torch
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from lerobot_parkformer.benchmark.runner import load_policy

    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("checkpoint")
    p.add_argument("--repo-id", default="lerobot_parkformer/parking_expert_lane_bev")
    p.add_argument("--root", default=None, help="dataset root (default: $HF_LEROBOT_HOME/<repo-id>)")
    p.add_argument("--lane-end-prob", type=float, default=0.5)
    p.add_argument("--min-offset", type=float, default=6.0)
    p.add_argument("--max-episodes", type=int, default=60, help="per group")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--output", default=None, help="write the figures as JSON here")
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)

    from lerobot.utils.constants import HF_LEROBOT_HOME

    root = Path(args.root) if args.root else Path(HF_LEROBOT_HOME) / args.repo_id
    groups = group_episodes(root, args.lane_end_prob)
    lp = load_policy(args.checkpoint, "parallel", device="cpu")
    ds = LeRobotDataset(args.repo_id, root=root)
    keys = list(lp.policy.config.required_input_keys())

    def predict(item: dict, state: torch.Tensor | None = None) -> np.ndarray:
        batch = {k: item[k][None].clone() for k in keys}
        if state is not None:
            batch["observation.state"][0] = state
        batch["task"] = [item["task"]]
        lp.policy.reset()
        with torch.inference_mode():
            action = lp.policy.select_action(lp.preprocessor(batch))
        return lp.postprocessor(action)[0].numpy()

    def agrees(pred: np.ndarray, label: np.ndarray) -> bool:
        return bool(abs(pred[1] - label[1]) < 0.3 and pred[2] == label[2])

    out: dict[str, Any] = {"checkpoint": args.checkpoint, "repo_id": args.repo_id, "groups": {}}
    print(f"{'group':14s} {'n (all)':>8s} " + " ".join(f"{'frame ' + str(t):>8s}" for t in FRAMES), end="")
    print(" " + " ".join(f"{'0<-1 ' + ','.join(STATE_NAMES[i][:5] for i in s):>22s}" for s in SWAPS))
    for name, items in groups.items():
        sel = [ep for ep, off in items if off >= args.min_offset][: args.max_episodes]
        if not sel:
            continue
        starts = [int(ds.meta.episodes[ep]["dataset_from_index"]) for ep in sel]
        # Each episode's frames 0, 1 and FRAMES, read once.
        frames = [{t: ds[f0 + t] for t in sorted({0, 1, *FRAMES})} for f0 in starts]
        frame_agree = {
            t: float(np.mean([agrees(predict(fr[t]), fr[t]["action"].numpy()) for fr in frames]))
            for t in FRAMES
        }
        swap_agree = {}
        for swap in SWAPS:
            hits = []
            for fr in frames:
                state = fr[0]["observation.state"].clone()
                state[list(swap)] = fr[1]["observation.state"][list(swap)]
                hits.append(agrees(predict(fr[0], state), fr[0]["action"].numpy()))
            swap_agree[",".join(STATE_NAMES[i] for i in swap)] = float(np.mean(hits))
        labels = [float(fr[0]["action"][1]) for fr in frames]
        out["groups"][name] = {
            "episodes": len(sel),
            "episodes_all_offsets": len(items),
            "agreement_by_frame": frame_agree,
            "frame0_agreement_with_frame1_state": swap_agree,
            "frame0_label_steer_counts": {
                "left_lock": sum(v > 0.5 for v in labels),
                "straight": sum(abs(v) <= 0.5 for v in labels),
                "right_lock": sum(v < -0.5 for v in labels),
            },
        }
        print(
            f"{name:14s} {len(sel):>3d} ({len(items):>3d}) "
            + " ".join(f"{frame_agree[t]:8.2f}" for t in FRAMES)
            + " "
            + " ".join(f"{v:22.2f}" for v in swap_agree.values())
        )
    if args.output:
        Path(args.output).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
