"""ParkFormer training on a tiny recorded LeRobotDataset, through LeRobot's factories."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from gym_parking.action_bins import ACTION_BINS_RELPATH, ActionBins, power_bins
from gym_parking.features import ACTION, lerobot_dataset_features

BINS = ActionBins(throttle_brake=power_bins(21, 2.0), steer=power_bins(31, 2.0))
IMAGE = 64
BEV = 32


def _record(root: Path, n_episodes: int = 2, n_frames: int = 16, seed: int = 0):
    """A tiny dataset in the features contract, with the recorder's meta/action_bins.json."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    rng = np.random.default_rng(seed)
    feats = lerobot_dataset_features((IMAGE, IMAGE), use_videos=False, bev_shape=(BEV, BEV))
    ds = LeRobotDataset.create("test/parkformer_tiny", fps=10, features=feats, root=root, use_videos=False)
    for _ in range(n_episodes):
        for t in range(n_frames):
            frame = {}
            for key, ft in feats.items():
                shape = ft["shape"]
                if ft["dtype"] == "image":
                    frame[key] = rng.integers(0, 255, shape, dtype=np.uint8)
                elif ft["dtype"] == "uint8":
                    frame[key] = (rng.random(shape) > 0.9).astype(np.uint8)
                else:
                    frame[key] = rng.normal(size=shape).astype(np.float32)
            ped = frame["observation.pedestrians"]
            ped[..., 6] = 1.0
            frame["observation.pedestrians_future"][..., 2] = 1.0
            frame["observation.depth"] = rng.uniform(0.0, 14.0, feats["observation.depth"]["shape"]).astype(
                np.float32
            )
            a = np.array([np.sin(0.4 * t), np.cos(0.3 * t), float(t > n_frames // 2)])
            frame[ACTION] = BINS.snap(a).astype(np.float32)
            frame["task"] = "park"
            ds.add_frame(frame)
        ds.save_episode()
    ds.finalize()
    BINS.save(root / ACTION_BINS_RELPATH)
    return ds


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("ds") / "parkformer_tiny"
    _record(root)
    return root


def _loader(root, cfg, episodes=None, batch_size=16):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    delta = {ACTION: [i / 10 for i in cfg.action_delta_indices]}
    ds = LeRobotDataset("test/parkformer_tiny", root=root, delta_timestamps=delta, episodes=episodes)
    return ds, torch.utils.data.DataLoader(ds, batch_size=batch_size, shuffle=False)


def _make(root, **overrides):
    """Policy and processors through LeRobot's own factories, features taken from the dataset."""
    from lerobot.policies.factory import make_policy, make_pre_post_processors

    from lerobot_parkformer.testing import tiny_config

    torch.manual_seed(0)
    cfg = tiny_config(image_size=IMAGE, bev_size=BEV, **overrides)
    cfg.input_features, cfg.output_features = {}, {}
    ds, loader = _loader(root, cfg, episodes=[0])
    policy = make_policy(cfg, ds_meta=ds.meta)
    pre, _ = make_pre_post_processors(policy.config, dataset_stats=ds.meta.stats)
    return policy, pre(next(iter(loader)))


def _fit(policy, batch, steps):
    opt = torch.optim.Adam(policy.parameters(), lr=3e-3)
    losses, info = [], {}
    policy.train()
    for _ in range(steps):
        loss, info = policy(batch)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
        if info["token_acc"] == 1.0 and info["ctrl_loss"] < 0.05:
            break
    return losses, info


def test_camera_path_losses_fall(tiny_dataset):
    policy, batch = _make(tiny_dataset, depth_loss_weight=0.5, bev_seg_loss_weight=0.5)
    losses, info = _fit(policy, batch, steps=20)
    assert {"ctrl_loss", "ped_loss", "depth_loss", "seg_loss"} <= set(info)
    assert np.mean(losses[-3:]) < 0.6 * np.mean(losses[:3])


def test_loss_falls_and_overfits_one_episode(tiny_dataset):
    # The fast bev_gt perception: everything after the BEV is the camera path's.
    policy, batch = _make(tiny_dataset, perception="bev_gt")
    # The tokenizer was rebuilt from the dataset's meta/action_bins.json.
    assert policy.config.action_bins == BINS and policy.model.tokenizer.vocab_size == 21 + 31 + 2 + 3
    assert batch[ACTION].shape == (16, 4, 3) and batch["action_is_pad"].any()  # episode end is padded
    losses, info = _fit(policy, batch, steps=150)
    assert np.mean(losses[-5:]) < 0.5 * np.mean(losses[:5])
    assert info["token_acc"] >= 0.98, info
    # Closed form check of the overfit: the decoded chunks reproduce the episode's (non-padded) actions.
    chunk = policy.predict_action_chunk(batch)
    keep = ~batch["action_is_pad"]
    match = (chunk - batch[ACTION]).abs().max(-1).values < 1e-6
    assert match[keep].float().mean() >= 0.95


@pytest.mark.slow
def test_lerobot_train_end_to_end_and_checkpoint_round_trip(tiny_dataset, tmp_path):
    """HF_HUB_OFFLINE=1 lerobot-train --policy.type=parkformer ... then from_pretrained of its checkpoint."""
    out = tmp_path / "run"
    env = {**os.environ, "HF_HUB_OFFLINE": "1"}
    cmd = [
        str(Path(sys.executable).parent / "lerobot-train"),
        "--policy.type=parkformer",
        "--dataset.repo_id=test/parkformer_tiny",
        f"--dataset.root={tiny_dataset}",
        "--policy.device=cpu",
        "--policy.push_to_hub=false",
        "--policy.perception=bev_gt",
        "--policy.bev_resolution=0.625",
        "--policy.d_model=32",
        "--policy.d_motion=16",
        "--policy.n_motion_heads=2",
        "--steps=4",
        "--batch_size=4",
        "--num_workers=0",
        "--save_freq=4",
        "--log_freq=2",
        f"--output_dir={out}",
        "--wandb.enable=false",
    ]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-4000:]
    ckpt = out / "checkpoints" / "000004" / "pretrained_model"
    cfg = json.loads((ckpt / "config.json").read_text())
    assert cfg["type"] == "parkformer" and cfg["steer_bins"] == list(BINS.steer)

    from lerobot_parkformer import ParkformerPolicy
    from lerobot_parkformer.testing import observation, synthetic_batch

    policy = ParkformerPolicy.from_pretrained(ckpt)
    obs = observation(synthetic_batch(1, image_size=IMAGE, bev_size=BEV))
    a = policy.select_action(obs)
    assert a.shape == (1, 3)
    torch.testing.assert_close(ParkformerPolicy.from_pretrained(ckpt).select_action(obs), a)
