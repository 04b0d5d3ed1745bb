"""The README's main job: the embedded checkpoint loads and drives both scenarios through the benchmark."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from lerobot_parkformer.demo import benchmark_args, main  # noqa: E402
from lerobot_parkformer.pretrained import (  # noqa: E402
    DEFAULT_CHECKPOINT,
    available_checkpoints,
    embedded_checkpoint,
)


def test_the_default_checkpoint_ships_small_with_its_provenance() -> None:
    assert DEFAULT_CHECKPOINT in available_checkpoints()
    path = embedded_checkpoint()
    size = sum(f.stat().st_size for f in path.iterdir())
    assert size < 20 * 2**20, f"embedded checkpoint is {size / 2**20:.1f} MB"
    for name in ("train_config.json", "TRAINING.md", "train.log"):
        assert (path / name).is_file(), name
    assert json.loads((path / "config.json").read_text())["type"] == "parkformer"


def test_missing_checkpoint_names_the_problem() -> None:
    with pytest.raises(FileNotFoundError, match="no_such_checkpoint"):
        embedded_checkpoint("no_such_checkpoint")


def test_demo_runs_the_embedded_checkpoint_in_both_scenarios(tmp_path: Path, capsys) -> None:
    out = tmp_path / "demo"
    assert "--quick" in benchmark_args(out, embedded_checkpoint())
    main(["--output-dir", str(out), "--limit", "1"])
    table = json.loads((out / "table.json").read_text())
    for scenario in ("perpendicular", "parallel"):
        rows = table["scenarios"][scenario]["rows"]
        assert set(rows) == {"expert", "parkformer"}
        assert rows["parkformer"]["metrics"]["SR"]["n"] == 1
        assert Path(rows["parkformer"]["videos"][0]).is_file()
    assert "parkformer" in capsys.readouterr().out
