"""Does an ``arc_hazard_input`` checkpoint's next pedal follow its hazard input? An open-loop probe (session 43).

On random frames of a recorded dataset, the network's probability of a throttle as its next pedal (the first
decoded token; :meth:`ParkformerPolicy.pedal_go_probability`'s quantity) three times: with the two hazard bits as
the arc test computes them, with both set to 0 and with both set to 1. The frames are grouped by the expert's label
(its next pedal a full brake or not) and by whether the arc test fires in the label's gear. A network that uses the
input gives a lower go probability with the bits at 1 than at 0; one whose map stayed at its zero start gives the
same three columns.

    HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1 python bench/hazard_probe.py \\
        /tmp/pf_hzla/checkpoints/last/pretrained_model --repo-id lerobot_parkformer/parking_s26_default_data_bev

Prints a small table and writes JSON with ``--output``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
from yield_probe import dataset_batch

VARIANTS = ("as computed", "both 0", "both 1")


def probe(checkpoint: Path, repo_id: str, samples: int, seed: int) -> dict[str, Any]:
    """Go probabilities (samples,) per variant, with the frames' labels and hazards, summarised per group."""
    import torch
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from lerobot_parkformer.benchmark.runner import load_policy

    lp = load_policy(checkpoint, "perpendicular", device="cpu")
    policy = lp.policy
    if not policy.config.arc_hazard_input:
        raise SystemExit(f"{checkpoint} was not trained with arc_hazard_input=True")
    model = policy.model
    lo, hi = model.tokenizer.id_range(0)
    go_ids = model.go_ids[lo:hi].float()
    brake_value = float(model.tokenizer.axis_values(0).min())
    ds = LeRobotDataset(repo_id)
    idx = np.sort(np.random.default_rng(seed).choice(len(ds), size=min(samples, len(ds)), replace=False))
    go = {v: [] for v in VARIANTS}
    hazard_in_gear, label_brake = [], []
    for chunk in np.array_split(idx, max(1, len(idx) // 64)):
        raw = dataset_batch(ds, chunk, extra_keys=("action",))
        actions = raw.pop("action")  # (b, 3): the expert's next control, read with the inputs
        batch = lp.preprocessor(raw)
        with torch.inference_mode():
            hazard = policy.arc_hazard(batch)  # (b, 2): forward, reverse
            for name, bits in zip(
                VARIANTS, (hazard, torch.zeros_like(hazard), torch.ones_like(hazard)), strict=True
            ):
                memory, _ = model.encode(batch, arc_hazard=bits)
                go[name].append((model.first_pedal_distribution(memory) * go_ids).sum(dim=-1).numpy())
        reverse = (actions[:, 2] > 0.5).long()
        hazard_in_gear.append(hazard.gather(1, reverse[:, None])[:, 0].bool().numpy())
        label_brake.append((actions[:, 0] <= brake_value + 1e-6).numpy())
    p = {v: np.concatenate(go[v]) for v in VARIANTS}
    h, b = np.concatenate(hazard_in_gear), np.concatenate(label_brake)
    groups = []
    for name, mask in (
        ("arc hazard, label brakes", h & b),
        ("arc hazard, label goes", h & ~b),
        ("no hazard, label brakes", ~h & b),
        ("no hazard, label goes", ~h & ~b),
        ("all frames", np.ones_like(h)),
    ):
        row: dict[str, Any] = {"group": name, "frames": int(mask.sum())}
        for v in VARIANTS:
            row[f"P(go) {v}"] = round(float(p[v][mask].mean()), 4) if mask.any() else None
        groups.append(row)
    shift = p["both 1"] - p["both 0"]
    return {
        "checkpoint": str(checkpoint),
        "repo_id": repo_id,
        "samples": int(len(idx)),
        "seed": seed,
        "hazard_map_column_norms": [
            round(float(x), 4) for x in model.hazard_embed.weight.detach().norm(dim=0)
        ],
        "mean P(go) both 1 - both 0": round(float(shift.mean()), 4),
        "median |P(go) both 1 - both 0|": round(float(np.median(np.abs(shift))), 4),
        "groups": groups,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("checkpoint", type=Path)
    ap.add_argument("--repo-id", required=True)
    ap.add_argument("--samples", type=int, default=1024)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--output", type=Path)
    args = ap.parse_args()
    import torch

    torch.set_num_threads(args.threads)
    out = probe(args.checkpoint, args.repo_id, args.samples, args.seed)
    print(f"{out['checkpoint']}: hazard map column norms (forward, reverse) {out['hazard_map_column_norms']}")
    print(
        f"P(go) with both bits 1 minus both 0: mean {out['mean P(go) both 1 - both 0']}, "
        f"median |.| {out['median |P(go) both 1 - both 0|']} over {out['samples']} frames"
    )
    print("| group | frames | " + " | ".join(f"P(go) {v}" for v in VARIANTS) + " |")
    print("|---|---|" + "---|" * len(VARIANTS))
    for r in out["groups"]:
        print(
            f"| {r['group']} | {r['frames']} | " + " | ".join(str(r[f"P(go) {v}"]) for v in VARIANTS) + " |"
        )
    if args.output:
        args.output.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
