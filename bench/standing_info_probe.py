"""Can a standing car's wait be told from its stall at all? The standing-information probe.

A ParkFormer network that stalls stands where the expert's label pulls away and waits where it holds, with about
the same pull-away probability at both (``bench/stall_probe.py``, ``bench/yield_probe.py``). This probe asks whether
the recorded inputs carry the difference: on a dataset's standing frames after the car has moved (the groups of
``yield_probe.standing_groups``), a small MLP classifier, trained on 80 % of the episodes, predicts the label (pull
away or hold) on the other 20 % from

- the ego state and the goal alone, then
- plus the walkers now (each walker's last history step: position, velocity, acceleration, mask), then
- plus the walkers' whole history,

and the ROC AUC on the held-out episodes is printed beside each checkpoint's own (its probability of a throttle as
the next pedal, ``ParkformerPolicy.pedal_go_probability``, on the same held-out frames). A classifier near 1.0 with
the network far below says the network falls short of what its inputs hold; both near the ego-only figure say the
label is not a clean function of what the network sees (the classifier leaves out the BEV raster, which holds the
walkers and the goal again, and the parked cars).

    HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1 python bench/standing_info_probe.py \\
        lerobot_parkformer/parking_s35_dagger_yo_ahead_bev \\
        --checkpoints lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --output out.json

A checkpoint trained on the dataset has seen its held-out episodes: its AUC there is partly in-sample.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

_SPEC = importlib.util.spec_from_file_location(
    "yield_probe", Path(__file__).resolve().parent / "yield_probe.py"
)
yield_probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(yield_probe)

FEATURE_SETS = ("ego + goal", "ego + goal + walkers now", "ego + goal + walker history")
GO_GROUP = "standing after moving, the label pulls away"
HOLD_GROUP = "standing after moving, the label holds"


def roc_auc(score: np.ndarray, label: np.ndarray) -> float:
    """Area under the ROC curve of ``score`` for the binary ``label`` (Mann-Whitney; tied scores share their mean
    rank). Raises ValueError when one class is missing."""
    label = np.asarray(label).astype(bool)
    n_pos, n_neg = int(label.sum()), int((~label).sum())
    if n_pos == 0 or n_neg == 0:
        raise ValueError(f"roc_auc needs both classes, got {n_pos} positive and {n_neg} negative")
    order = np.argsort(score, kind="mergesort")
    s = np.asarray(score)[order]
    ranks = np.empty(len(s))
    start = 0
    for end in np.r_[np.flatnonzero(np.diff(s) != 0) + 1, len(s)]:  # runs of equal scores
        ranks[order[start:end]] = (start + 1 + end) / 2.0
        start = end
    return float((ranks[label].sum() - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg))


def episode_split(episode: np.ndarray, test_share: float, seed: int) -> np.ndarray:
    """(N,) episode index per frame -> (N,) bool, True for frames of the held-out episodes (a ``test_share`` of the
    distinct episodes, at least one, drawn with ``seed``)."""
    if not 0 < test_share < 1:
        raise ValueError(f"test_share must be in (0, 1), got {test_share}")
    eps = np.unique(episode)
    if len(eps) < 2:
        raise ValueError("an episode split needs at least two episodes")
    n_test = max(1, int(len(eps) * test_share))
    test = np.random.default_rng(seed).choice(eps, size=n_test, replace=False)
    return np.isin(episode, test)


def features(state: np.ndarray, goal: np.ndarray, pedestrians: np.ndarray, which: str) -> np.ndarray:
    """state (N, 4), goal (N, 3), pedestrians (N, K, H, 7) -> (N, F) float32 for one of ``FEATURE_SETS``."""
    parts = [state, goal]
    if which == FEATURE_SETS[1]:
        parts.append(pedestrians[:, :, -1, :].reshape(len(state), -1))
    elif which == FEATURE_SETS[2]:
        parts.append(pedestrians.reshape(len(state), -1))
    elif which != FEATURE_SETS[0]:
        raise ValueError(f"unknown feature set {which!r}; one of {FEATURE_SETS}")
    return np.concatenate(parts, axis=1).astype(np.float32)


def fit_and_score(
    x_train: np.ndarray, y_train: np.ndarray, x_test: np.ndarray, epochs: int = 60, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Standardize on the training frames, fit a 2 x 128 ReLU MLP with binary cross-entropy (Adam, lr 1e-3, weight
    decay 1e-4, batch 256) -> (train scores, test scores), each a probability of the positive label."""
    import torch

    mu, sd = x_train.mean(0), x_train.std(0) + 1e-6
    xtr = torch.from_numpy((x_train - mu) / sd)
    xte = torch.from_numpy((x_test - mu) / sd)
    ytr = torch.from_numpy(y_train.astype(np.float32))
    gen = torch.Generator().manual_seed(seed)
    torch.manual_seed(seed)
    net = torch.nn.Sequential(
        torch.nn.Linear(xtr.shape[1], 128),
        torch.nn.ReLU(),
        torch.nn.Linear(128, 128),
        torch.nn.ReLU(),
        torch.nn.Linear(128, 1),
    )
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-4)
    for _ in range(epochs):
        perm = torch.randperm(len(xtr), generator=gen)
        for b in range(0, len(xtr), 256):
            j = perm[b : b + 256]
            loss = torch.nn.functional.binary_cross_entropy_with_logits(net(xtr[j])[:, 0], ytr[j])
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        return torch.sigmoid(net(xtr)[:, 0]).numpy(), torch.sigmoid(net(xte)[:, 0]).numpy()


def network_scores(checkpoint: str, ds: Any, frames: np.ndarray, batch_size: int = 64) -> np.ndarray:
    """A checkpoint's probability of a throttle as its next pedal on dataset ``frames`` (indices) -> (len,)."""
    import torch

    from lerobot_parkformer.benchmark.runner import load_policy

    lp = load_policy(checkpoint, "perpendicular", device="cpu")
    out = []
    for b in range(0, len(frames), batch_size):
        batch = yield_probe.dataset_batch(ds, frames[b : b + batch_size])
        with torch.inference_mode():
            out.append(lp.policy.pedal_go_probability(lp.preprocessor(batch)).numpy())
    return np.concatenate(out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("repo_id", help="a recorded LeRobotDataset (from $HF_LEROBOT_HOME)")
    p.add_argument(
        "--checkpoints", nargs="*", default=[], help="ParkFormer checkpoints to score on the same frames"
    )
    p.add_argument("--test-share", type=float, default=0.2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--epochs", type=int, default=60)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--output", type=Path, default=None)
    args = p.parse_args(argv)

    import torch
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from gym_parking.features import OBS_GOAL, OBS_PEDESTRIANS, OBS_STATE

    torch.set_num_threads(args.threads)
    t0 = time.time()
    ds = LeRobotDataset(args.repo_id)
    hf = ds.hf_dataset.with_format("numpy")
    actions, state, episode = np.stack(hf["action"]), np.stack(hf[OBS_STATE]), np.asarray(hf["episode_index"])
    groups = yield_probe.standing_groups(actions, state, episode)
    frames = np.flatnonzero(groups[GO_GROUP] | groups[HOLD_GROUP])
    if len(frames) == 0:
        raise SystemExit(f"{args.repo_id}: no standing frames after moving")
    sub = hf.select(frames.tolist())  # only the standing frames' walkers and goals are read
    goal, peds = np.stack(sub[OBS_GOAL]), np.stack(sub[OBS_PEDESTRIANS])
    label = groups[GO_GROUP][frames]
    test = episode_split(episode[frames], args.test_share, args.seed)
    out: dict[str, Any] = {
        "repo_id": args.repo_id,
        "frames": int(len(frames)),
        "pull_away_share": float(label.mean()),
        "test_frames": int(test.sum()),
        "test_episodes": int(len(np.unique(episode[frames][test]))),
        "seed": args.seed,
        "classifier": [],
        "checkpoints": [],
    }
    print(f"{len(frames)} standing frames ({label.mean():.1%} pull away), {test.sum()} held out", flush=True)
    for which in FEATURE_SETS:
        x = features(state[frames], goal, peds, which)
        s_tr, s_te = fit_and_score(x[~test], label[~test], x[test], args.epochs, args.seed)
        row = {
            "features": which,
            "train_auc": roc_auc(s_tr, label[~test]),
            "test_auc": roc_auc(s_te, label[test]),
        }
        out["classifier"].append(row)
        print(f"MLP, {which}: held-out AUC {row['test_auc']:.3f} (train {row['train_auc']:.3f})", flush=True)
    for ck in args.checkpoints:
        score = network_scores(ck, ds, frames[test])
        row = {
            "checkpoint": ck,
            "test_auc": roc_auc(score, label[test]),
            "p_go_pull_away": float(score[label[test]].mean()),
            "p_go_hold": float(score[~label[test]].mean()),
        }
        out["checkpoints"].append(row)
        print(
            f"{ck}: held-out AUC {row['test_auc']:.3f} (P(go) {row['p_go_pull_away']:.3f} / {row['p_go_hold']:.3f})"
        )
    out["seconds"] = round(time.time() - t0, 1)
    if args.output:
        args.output.write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
