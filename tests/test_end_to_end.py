"""The whole pipeline through LeRobot's own entry points: record expert episodes, train with lerobot-train,
evaluate the checkpoint with lerobot-eval in the world."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from parking_dataset.record import RecordOptions, record_dataset  # noqa: E402
from parking_dataset.settings import QualityFilter, RecordSettings  # noqa: E402

REPO_ID = "test/parking_e2e"


def test_record_train_evaluate(tmp_path: Path) -> None:
    home = tmp_path / "lerobot_home"
    root = home / REPO_ID
    # Two short expert episodes (one per scenario) at 64 x 64, filter off: the point is the plumbing.
    settings = RecordSettings(
        episodes=2,
        seed=3,
        image_size=(64, 64),
        max_steps=15,
        quality=QualityFilter(max_position_error=1e9, max_orientation_error_deg=1e9, require_success=False),
    )
    result = record_dataset(settings, RecordOptions(repo_id=REPO_ID, root=root, workers=0, progress=False))
    assert result.episodes == 2 and result.frames == 30

    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_LEROBOT_HOME": str(home)}
    out = tmp_path / "train"
    bin_dir = Path(sys.executable).parent
    train = [
        str(bin_dir / "lerobot-train"),
        "--policy.type=parkformer",
        f"--dataset.repo_id={REPO_ID}",  # found in the LeRobot cache by its repo id, offline
        "--dataset.video_backend=pyav",
        "--policy.device=cpu",
        "--policy.push_to_hub=false",
        "--policy.d_model=32",
        "--policy.dim_feedforward=64",
        "--policy.n_heads=2",
        "--policy.n_encoder_layers=1",
        "--policy.n_decoder_layers=1",
        "--policy.depth_bins=8",
        "--steps=3",
        "--batch_size=2",
        "--num_workers=0",
        "--save_freq=3",
        "--log_freq=1",
        "--wandb.enable=false",
        f"--output_dir={out}",
    ]
    proc = subprocess.run(train, capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    ckpt = out / "checkpoints" / "last" / "pretrained_model"
    assert (ckpt / "model.safetensors").exists() and (ckpt / "config.json").exists()
    assert json.loads((ckpt / "config.json").read_text())["type"] == "parkformer"

    eval_dir = tmp_path / "eval"
    evaluate = [
        str(bin_dir / "lerobot-eval"),
        f"--policy.path={ckpt}",
        "--env.type=parking",
        "--env.task=Parallel-v0",
        "--env.image_size=64",
        "--env.episode_length=5",
        "--eval.n_episodes=1",
        "--eval.batch_size=1",
        "--policy.device=cpu",
        f"--output_dir={eval_dir}",
    ]
    proc = subprocess.run(evaluate, capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    info = json.loads((eval_dir / "eval_info.json").read_text())
    assert "overall" in info and "pc_success" in info["overall"]
    assert list(eval_dir.rglob("*.mp4")), "lerobot-eval wrote no video"
