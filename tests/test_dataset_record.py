"""A small recording, read back through LeRobot: loading, make_dataset with delta timestamps, image fidelity,
exact action tokens, our metadata, and validation of damaged copies."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from lerobot.configs.default import DatasetConfig  # noqa: E402
from lerobot.configs.train import TrainPipelineConfig  # noqa: E402
from lerobot.datasets.factory import make_dataset  # noqa: E402
from lerobot.datasets.lerobot_dataset import LeRobotDataset  # noqa: E402
from lerobot.policies.act.configuration_act import ACTConfig  # noqa: E402

from gym_parking.action_bins import ActionBins  # noqa: E402
from gym_parking.features import (  # noqa: E402
    ACTION,
    CAMERA_KEYS,
    OBS_PEDESTRIANS,
    OBS_PEDESTRIANS_FUTURE,
    lerobot_dataset_features,
    unpack_bev,
)
from gym_parking.rig import CAMERA_NAMES  # noqa: E402
from lerobot_parkformer.tokenizer import ControlTokenizer  # noqa: E402
from parking_dataset.drivers import make_driver  # noqa: E402
from parking_dataset.episode import make_env, rollout  # noqa: E402
from parking_dataset.record import RecordOptions, record_dataset  # noqa: E402
from parking_dataset.settings import QualityFilter, RecordSettings  # noqa: E402
from parking_dataset.validate import validate_dataset  # noqa: E402

REPO_ID = "test/parking_small"
DRIVER = "test_dataset_drivers:Creep"
SETTINGS = RecordSettings(
    episodes=3,
    seed=7,
    max_steps=12,
    driver=DRIVER,
    quality=QualityFilter(max_position_error=1e9, max_orientation_error_deg=1e9, require_success=False),
)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    """3 short episodes (2 perpendicular, 1 parallel) in 2 segments, recorded in this process and merged."""
    root = tmp_path_factory.mktemp("rec") / "parking_small"
    result = record_dataset(
        SETTINGS, RecordOptions(repo_id=REPO_ID, root=root, workers=0, segment_episodes=2, progress=False)
    )
    assert result.root == root and result.episodes == 3 and result.frames == 36
    return root


def test_loads_with_lerobot(recorded: Path) -> None:
    ds = LeRobotDataset(REPO_ID, root=recorded, video_backend="pyav")
    assert ds.num_episodes == 3 and ds.num_frames == 36 and ds.fps == 10
    expected = lerobot_dataset_features(bev_shape=None, depth=False)
    for key, ft in expected.items():
        assert tuple(ds.features[key]["shape"]) == tuple(ft["shape"]), key
    item = ds[13]  # second episode, second frame: crosses the first segment boundary
    assert item["episode_index"].item() == 1 and item["frame_index"].item() == 1
    for key in CAMERA_KEYS:
        assert item[key].shape == (3, 128, 128) and item[key].dtype == torch.float32
    assert item[OBS_PEDESTRIANS].shape == (4, 10, 7) and item[OBS_PEDESTRIANS_FUTURE].shape == (4, 10, 3)
    tasks = {ds[i]["task"] for i in (0, 35)}
    assert len(tasks) == 2 and any("Parallel" in t for t in tasks)
    # The card and our metadata are in place; the default LeRobot layout is used.
    assert (recorded / "README.md").read_text().count("ParkFormer") >= 1
    assert (recorded / "videos" / CAMERA_KEYS[0] / "chunk-000" / "file-000.mp4").is_file()


def test_make_dataset_with_delta_timestamps(recorded: Path) -> None:
    cfg = TrainPipelineConfig(
        dataset=DatasetConfig(repo_id=REPO_ID, root=str(recorded), video_backend="pyav"),
        policy=ACTConfig(chunk_size=4, n_action_steps=4, device="cpu", push_to_hub=False),
    )
    ds = make_dataset(cfg)
    assert ds.delta_timestamps is not None and len(ds.delta_timestamps[ACTION]) == 4
    item = ds[10]  # frame 10 of a 12-frame episode: the last two action steps are padding
    assert item[ACTION].shape == (4, 3)
    assert item["action_is_pad"].tolist() == [False, False, True, True]


def test_images_decode_to_the_rendered_frames(recorded: Path) -> None:
    ds = LeRobotDataset(REPO_ID, root=recorded, video_backend="pyav")
    # Render the first episode again: the env, its seed and the scripted driver are deterministic.
    env = make_env("perpendicular", SETTINGS)
    rendered = rollout(env, make_driver(DRIVER), SETTINGS.seed, SETTINGS).frames
    assert len(rendered) == 12
    errors, others = [], []
    for t in (0, 5, 11):
        item = ds[t]
        for i, key in enumerate(CAMERA_KEYS):
            decoded = item[key].permute(1, 2, 0).numpy() * 255.0
            errors.append(np.abs(decoded - rendered[t][key]).mean())
            other = CAMERA_KEYS[(i + 1) % len(CAMERA_KEYS)]  # the same instant seen by the next camera
            others.append(np.abs(decoded - rendered[t][other]).mean())
    # AV1 at crf 30 on 128 x 128 costs a couple of grey levels on average; a wrong image is far off.
    assert max(errors) < 5.0, errors
    assert min(others) > 3 * max(errors), (errors, others)


def test_actions_tokenize_and_decode_exactly(recorded: Path) -> None:
    bins = ActionBins.from_dataset_root(recorded)
    assert bins is not None and bins.sizes == (41, 61, 2)
    ds = LeRobotDataset(REPO_ID, root=recorded, video_backend="pyav")
    actions = torch.stack([torch.as_tensor(a) for a in ds.hf_dataset[ACTION]]).float()
    assert torch.unique(actions[:, 2]).tolist() == [0.0, 1.0]  # the driver reverses
    tok = ControlTokenizer(bins, n_steps=1)
    tokens = tok.encode(actions[:, None, :])
    decoded = tok.decode(tokens[:, 1:-1])[:, 0]
    assert torch.equal(decoded, actions)
    np.testing.assert_array_equal(bins.from_indices(bins.to_indices(actions.numpy())), actions.numpy())


def test_metadata_records_rig_seeds_and_outcomes(recorded: Path) -> None:
    rig = json.loads((recorded / "meta" / "parking_rig.json").read_text())
    assert [c["name"] for c in rig["cameras"]] == list(CAMERA_NAMES)
    episodes = json.loads((recorded / "meta" / "parking_episodes.json").read_text())["episodes"]
    assert [e["seed"] for e in episodes] == [7, 8, 9]
    assert [e["scenario"] for e in episodes] == ["perpendicular", "perpendicular", "parallel"]
    assert all(e["termination"] == "max_steps" and e["steps"] == 12 for e in episodes)
    info = json.loads((recorded / "meta" / "parking_dataset.json").read_text())
    assert info["settings"]["driver"] == DRIVER and info["expert"]["kept"] == 3
    assert info["seeds"]["base_seed"] == 7


def test_validation_passes(recorded: Path) -> None:
    report = validate_dataset(recorded, full_decode=True)
    assert report.ok, report.format()
    assert report.summary["episodes"] == 3 and report.summary["cameras"] == 4


def _copy(src: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "copy"
    shutil.copytree(src, dst)
    return dst


def test_validation_names_a_missing_feature(recorded: Path, tmp_path: Path) -> None:
    root = _copy(recorded, tmp_path)
    info_path = root / "meta" / "info.json"
    info = json.loads(info_path.read_text())
    del info["features"][OBS_PEDESTRIANS]
    del info["features"]["observation.images.rear"]
    info_path.write_text(json.dumps(info))
    report = validate_dataset(root)
    assert not report.ok
    text = "\n".join(report.errors)
    assert f"feature '{OBS_PEDESTRIANS}' is missing" in text
    assert "feature 'observation.images.rear' is missing" in text and "3 camera video features" in text


@pytest.mark.parametrize(
    "relpath",
    ["data/chunk-000/file-000.parquet", "videos/observation.images.left/chunk-000/file-000.mp4"],
)
def test_validation_names_a_truncated_file(recorded: Path, tmp_path: Path, relpath: str) -> None:
    root = _copy(recorded, tmp_path)
    path = root / relpath
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    report = validate_dataset(root)
    assert not report.ok
    assert any(relpath in e for e in report.errors), report.format()


def test_validation_names_actions_off_the_bins(recorded: Path, tmp_path: Path) -> None:
    root = _copy(recorded, tmp_path)
    bins_path = root / "meta" / "action_bins.json"
    bins = json.loads(bins_path.read_text())
    bins["steer"] = [-1.0, 0.0, 1.0]  # the recorded steering values are not on this grid
    bins_path.write_text(json.dumps(bins))
    report = validate_dataset(root, check_videos=False)
    assert any("not on the action bins" in e for e in report.errors), report.format()


def test_cli_validate_names_the_problem(recorded: Path, tmp_path: Path, capsys) -> None:
    from parking_dataset.cli import main

    assert main(["validate", "--root", str(recorded), "--repo-id", REPO_ID]) == 0
    assert main(["info", "--root", str(recorded)]) == 0
    assert "3 episodes, 36 frames" in capsys.readouterr().out
    root = _copy(recorded, tmp_path)
    (root / "meta" / "parking_rig.json").unlink()
    capsys.readouterr()
    assert main(["validate", "--root", str(root)]) == 1
    assert "meta/parking_rig.json is missing" in capsys.readouterr().out


def test_cli_record_refuses_to_overwrite(recorded: Path, capsys) -> None:
    from parking_dataset.cli import main

    before = sorted(p.name for p in recorded.rglob("*"))
    args = ["record", "--root", str(recorded), "--episodes", "1", "--driver", DRIVER, "--no-progress"]
    assert main(args) == 2
    assert "already holds a dataset" in capsys.readouterr().err
    assert sorted(p.name for p in recorded.rglob("*")) == before


def test_push_offline_or_without_token_fails_clearly_and_keeps_the_dataset(
    recorded: Path, monkeypatch, capsys
) -> None:
    from huggingface_hub import constants as hf_constants

    import parking_dataset.publish as publish
    from parking_dataset.cli import main

    before = {p: p.stat().st_mtime_ns for p in recorded.rglob("*") if p.is_file()}
    monkeypatch.setattr(hf_constants, "HF_HUB_OFFLINE", True)
    assert main(["push", "--root", str(recorded), "--repo-id", REPO_ID]) == 3
    assert "HF_HUB_OFFLINE is set" in capsys.readouterr().err

    monkeypatch.setattr(hf_constants, "HF_HUB_OFFLINE", False)
    monkeypatch.setattr(publish, "get_token", lambda: None)
    with pytest.raises(publish.PublishError, match="No Hugging Face token"):
        publish.push_dataset(REPO_ID, recorded)
    assert {p: p.stat().st_mtime_ns for p in recorded.rglob("*") if p.is_file()} == before
    assert LeRobotDataset(REPO_ID, root=recorded, video_backend="pyav").num_frames == 36


def test_depth_and_bev_targets(tmp_path: Path) -> None:
    settings = RecordSettings(
        episodes=2,
        max_steps=6,
        depth=True,
        bev=True,
        driver=DRIVER,
        quality=QualityFilter(max_position_error=1e9, max_orientation_error_deg=1e9, require_success=False),
    )
    root = tmp_path / "aux"
    record_dataset(settings, RecordOptions(repo_id="test/aux", root=root, workers=0, progress=False))
    ds = LeRobotDataset("test/aux", root=root, video_backend="pyav")
    item = ds[3]
    depth, packed = item["observation.depth"], item["observation.bev"]
    assert depth.shape == (4, 16, 16) and packed.shape == (64, 64) and int(packed.max()) < 32
    bev = torch.from_numpy(unpack_bev(packed.numpy()))
    assert float(depth.max()) <= 12.5 and float(depth.min()) >= 0.0 and float(depth.max()) > 0.5
    assert (
        set(torch.unique(bev).tolist()) <= {0, 1} and bev[0].sum() > 0
    )  # the ego is drawn in its own raster
    assert validate_dataset(root).ok


def test_camera_free_recording_with_action_noise(tmp_path: Path) -> None:
    """``--no-cameras --bev --action-noise``: no camera features, a valid dataset, and clean recorded labels."""
    settings = RecordSettings(
        episodes=2,
        max_steps=20,
        bev=True,
        cameras=False,
        action_noise=0.3,
        driver=DRIVER,
        quality=QualityFilter(max_position_error=1e9, max_orientation_error_deg=1e9, require_success=False),
    )
    root = tmp_path / "nocam"
    record_dataset(settings, RecordOptions(repo_id="test/nocam", root=root, workers=0, progress=False))
    ds = LeRobotDataset("test/nocam", root=root)
    assert not any(k.startswith("observation.images.") for k in ds.meta.features)
    assert ds[0]["observation.bev"].shape == (64, 64)
    assert validate_dataset(root).ok
    # The frames record the driver's (snapped) control, not the noisy one the env executed.
    bins = ActionBins.load(root / "meta" / "action_bins.json")
    actions = np.stack([ds[i][ACTION].numpy() for i in range(len(ds))])
    assert np.allclose(bins.snap(actions), actions)


def test_action_noise_is_deterministic_and_changes_the_trajectory() -> None:
    quality = QualityFilter(max_position_error=1e9, max_orientation_error_deg=1e9, require_success=False)
    base = dict(episodes=1, max_steps=25, bev=True, cameras=False, driver=DRIVER, quality=quality)
    noisy = RecordSettings(**base, action_noise=0.3)
    clean = RecordSettings(**base)

    def states(settings: RecordSettings) -> np.ndarray:
        env = make_env("perpendicular", settings)
        rec = rollout(env, make_driver(DRIVER), seed=11, settings=settings)
        return np.stack([f["observation.state"] for f in rec.frames])

    a, b, c = states(noisy), states(noisy), states(clean)
    assert np.array_equal(a, b)  # same seed, same noise, same episode
    assert not np.allclose(a, c)  # the noise is executed


def test_camera_free_settings_need_the_bev() -> None:
    with pytest.raises(ValueError, match="camera-free"):
        RecordSettings(cameras=False)
    with pytest.raises(ValueError, match="camera-free"):
        RecordSettings(cameras=False, bev=True, depth=True)
    with pytest.raises(ValueError, match="action_noise"):
        RecordSettings(action_noise=-0.1)


def test_act_built_on_the_recording_drives_the_benchmark_runner(recorded: Path, tmp_path: Path) -> None:
    """LeRobot's ACT, built on this recording's features and statistics and saved as a checkpoint, drives protocol
    runs through the benchmark's batched runner: the path of the benchmark's ACT row (a small, untrained ACT; the
    row itself is `configs/act_cpu.json`)."""
    from lerobot.policies import make_policy, make_pre_post_processors

    from lerobot_parkformer.benchmark.protocol import make_runs
    from lerobot_parkformer.benchmark.runner import load_policy, run_policy

    ds = LeRobotDataset(REPO_ID, root=recorded, video_backend="pyav")
    cfg = ACTConfig(
        chunk_size=4,
        n_action_steps=2,
        dim_model=32,
        dim_feedforward=64,
        n_heads=2,
        n_encoder_layers=1,
        n_decoder_layers=1,
        latent_dim=8,
        pretrained_backbone_weights=None,
        device="cpu",
        push_to_hub=False,
    )
    policy = make_policy(cfg, ds_meta=ds.meta)
    assert set(policy.config.image_features) == set(CAMERA_KEYS)
    pre, post = make_pre_post_processors(cfg, dataset_stats=ds.meta.stats)
    ckpt = tmp_path / "act"
    policy.save_pretrained(ckpt)
    pre.save_pretrained(ckpt)
    post.save_pretrained(ckpt)
    lp = load_policy(ckpt, "perpendicular", episode_length=6)
    assert lp.env_cfg.image_size == 128 and lp.policy.config.type == "act"
    runs = make_runs("perpendicular", quick=True)[:2]
    records = run_policy(lp, runs, batch_size=2)
    assert [r.seed for r in records] == [r.seed for r in runs]
    assert all(1 <= r.steps <= 6 and r.termination is not None for r in records)
