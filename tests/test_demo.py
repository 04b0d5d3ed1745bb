"""The README's main job: the embedded checkpoint loads and drives both scenarios through the benchmark."""

from __future__ import annotations

import json
import os
from dataclasses import fields
from pathlib import Path

import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from lerobot_parkformer.configuration_parkformer import ParkformerConfig  # noqa: E402
from lerobot_parkformer.demo import benchmark_args, main  # noqa: E402
from lerobot_parkformer.pretrained import (  # noqa: E402
    DEFAULT_CHECKPOINT,
    STACK_CHECKPOINT,
    available_checkpoints,
    embedded_checkpoint,
)


@pytest.mark.parametrize("name", available_checkpoints())
def test_every_embedded_checkpoint_ships_small_with_its_provenance(name: str) -> None:
    path = embedded_checkpoint(name)
    size = sum(f.stat().st_size for f in path.iterdir())
    assert size < 20 * 2**20, f"embedded checkpoint {name} is {size / 2**20:.1f} MB"
    for file in ("train_config.json", "TRAINING.md", "train.log"):
        assert (path / file).is_file(), file
    config = json.loads((path / "config.json").read_text())
    assert config["type"] == "parkformer"
    # A shipped checkpoint must not lean on files outside itself (an ensemble member in /tmp, say).
    assert not config.get("ensemble_paths"), config.get("ensemble_paths")


def test_the_default_and_the_stack_ship() -> None:
    assert {DEFAULT_CHECKPOINT, STACK_CHECKPOINT} <= set(available_checkpoints())
    saved = json.loads((embedded_checkpoint() / "config.json").read_text())
    # The default predates most options: a field its config.json lacks takes ParkformerConfig's default.
    default = {
        f.name: saved.get(f.name, getattr(ParkformerConfig, f.name, None)) for f in fields(ParkformerConfig)
    }
    # The default is the network alone: greedy decoding and no test-time rule.
    assert default["decoding"] == "greedy"
    assert default["pedestrian_guard"] == "none"
    assert not default["obstacle_brake"] and not default["park_hold"] and not default["mirror_ensemble"]
    assert not default["pedal_mean_moving"] and not default["obstacle_slow_speed"]


def test_the_stack_checkpoint_is_session_48s_stack_on_a_mirror_trained_fine_tune() -> None:
    path = embedded_checkpoint(STACK_CHECKPOINT)
    config = json.loads((path / "config.json").read_text())
    expected = {
        "decoding": "steer_mean",
        "pedestrian_guard": "arc_resume",
        "pedestrian_guard_unstall_steps": 10,
        "pedestrian_guard_lookahead_m": 2.0,
        "obstacle_brake": True,
        "park_hold": True,
        "mirror_ensemble": True,
        "mirror_ensemble_scenarios": ["perpendicular"],
        "obstacle_slow_speed": 0.0,
    }
    assert {k: config[k] for k in expected} == expected
    train = json.loads((path / "train_config.json").read_text())
    # TRAINING.md's recipe: 1,000 steps from the default with mirror augmentation 0.5.
    assert train["steps"] == 1000
    assert train["policy"]["mirror_augment_prob"] == 0.5
    assert train["policy"]["steer_change_loss_weight"] == 3.0
    assert "step:1K" in (path / "train.log").read_text()
    weights = (path / "model.safetensors").read_bytes()
    assert weights != (embedded_checkpoint() / "model.safetensors").read_bytes()


def test_missing_checkpoint_names_the_problem() -> None:
    with pytest.raises(FileNotFoundError, match="no_such_checkpoint"):
        embedded_checkpoint("no_such_checkpoint")


@pytest.mark.parametrize("embedded", [None, STACK_CHECKPOINT])
def test_demo_runs_the_embedded_checkpoint_in_both_scenarios(
    tmp_path: Path, capsys, embedded: str | None
) -> None:
    out = tmp_path / "demo"
    assert "--quick" in benchmark_args(out, embedded_checkpoint())
    main(["--output-dir", str(out), "--limit", "1"] + (["--embedded", embedded] if embedded else []))
    table = json.loads((out / "table.json").read_text())
    for scenario in ("perpendicular", "parallel"):
        rows = table["scenarios"][scenario]["rows"]
        assert set(rows) == {"expert", "parkformer"}
        assert rows["parkformer"]["metrics"]["SR"]["n"] == 1
        assert Path(rows["parkformer"]["videos"][0]).is_file()
    assert "parkformer" in capsys.readouterr().out
    # The stack's table must say that its row is the network under rules, not ParkFormer alone.
    marked = "Rows with a test-time rule on top of the network" in (out / "table.md").read_text()
    assert marked == (embedded is not None)


def test_demo_names_a_bad_embedded_checkpoint(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="no_such_checkpoint"):
        main(["--output-dir", str(tmp_path), "--embedded", "no_such_checkpoint"])
    with pytest.raises(SystemExit):
        main(["--output-dir", str(tmp_path), "--embedded", STACK_CHECKPOINT, "--checkpoint", str(tmp_path)])
