"""DAgger recording (the shipped policy drives, the expert labels) and ``parking-dataset combine``."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from lerobot.datasets.lerobot_dataset import LeRobotDataset  # noqa: E402

from gym_parking.action_bins import DEFAULT_ACTION_BINS  # noqa: E402
from gym_parking.features import ACTION, OBS_STATE  # noqa: E402
from lerobot_parkformer.pretrained import embedded_checkpoint  # noqa: E402
from parking_dataset.cli import main as dataset_cli  # noqa: E402
from parking_dataset.combine import CombineError, combine_datasets  # noqa: E402
from parking_dataset.drivers import make_driver  # noqa: E402
from parking_dataset.episode import make_env, rollout  # noqa: E402
from parking_dataset.record import RecordOptions, record_dataset  # noqa: E402
from parking_dataset.settings import QualityFilter, RecordSettings  # noqa: E402
from parking_dataset.validate import validate_dataset  # noqa: E402

KEEP_ALL = QualityFilter(max_position_error=1e9, max_orientation_error_deg=1e9, require_success=False)
STEPS = 40


def _settings(share: float) -> RecordSettings:
    return RecordSettings(
        episodes=1,
        max_steps=STEPS,
        bev=True,
        cameras=False,
        driver="dagger",
        dagger_policy=str(embedded_checkpoint()),
        dagger_expert_share=share,
        quality=KEEP_ALL,
    )


def _episode(settings: RecordSettings, seed: int, driver=None):
    env = make_env("perpendicular", settings)
    driver = driver or make_driver(settings.driver, settings.dagger_policy, settings.dagger_expert_share)
    return rollout(env, driver, seed=seed, settings=settings), driver


def _stack(rec, key: str) -> np.ndarray:
    return np.stack([f[key] for f in rec.frames])


def test_expert_share_one_is_the_expert_episode_bit_for_bit() -> None:
    """With the expert's label always executed, DAgger's episode is the expert's own recording."""
    dagger, _ = _episode(_settings(1.0), seed=3)
    expert_settings = RecordSettings(episodes=1, max_steps=STEPS, bev=True, cameras=False, quality=KEEP_ALL)
    expert, _ = _episode(expert_settings, seed=3, driver=make_driver("expert"))
    for key in (OBS_STATE, ACTION, "observation.goal", "observation.bev", "observation.pedestrians"):
        assert np.array_equal(_stack(dagger, key), _stack(expert, key)), key


def test_policy_drives_expert_labels_and_the_episode_is_deterministic() -> None:
    settings = _settings(0.0)
    a, driver = _episode(settings, seed=5)
    b, _ = _episode(settings, seed=5, driver=driver)  # the same driver object again: its state is reset
    for key in (OBS_STATE, ACTION, "observation.goal"):
        assert np.array_equal(_stack(a, key), _stack(b, key)), key
    assert driver.policy_steps == len(b.frames)  # share 0: the policy's action executed at every step
    labels = _stack(a, ACTION)
    assert np.array_equal(DEFAULT_ACTION_BINS.snap(labels), labels)
    # The policy drove: the states leave the expert's own episode of the same seed.
    expert_settings = RecordSettings(episodes=1, max_steps=STEPS, bev=True, cameras=False, quality=KEEP_ALL)
    expert_only, _ = _episode(expert_settings, seed=5, driver=make_driver("expert"))
    assert not np.array_equal(_stack(a, OBS_STATE), _stack(expert_only, OBS_STATE))


def test_mixing_draw_depends_on_the_seed_only() -> None:
    settings = _settings(0.5)
    _, driver = _episode(settings, seed=8)
    first = driver.policy_steps
    _episode(settings, seed=8, driver=driver)
    assert driver.policy_steps == first
    assert 0 < first < STEPS


def test_stall_takeover_hands_a_standing_car_to_the_expert_when_it_would_pull_away() -> None:
    driver = make_driver("dagger", str(embedded_checkpoint()), 0.0, stall_takeover_s=0.3, takeover_steps=2)
    env = make_env("perpendicular", _settings(0.0))
    env.reset(seed=1)
    driver.reset(env)  # standstill speed and control period come from the env
    go, brake = np.array([0.3, 0.0, 1.0], np.float32), np.array([-1.0, 0.0, 0.0], np.float32)
    label = {"now": go}
    driver.expert.act = lambda obs: label["now"]
    driver.policy_action = lambda obs: brake
    standing, moving = (
        {"agent_pos": np.zeros(4, np.float32)},
        {"agent_pos": np.array([0.5, 0, 0, 0], np.float32)},
    )
    executed = []
    for obs in [standing] * 6 + [moving, standing, standing]:
        assert np.array_equal(driver.act(obs), label["now"])  # the recorded label is always the expert's
        executed.append(driver.executed_action()[0])
    # Standing 0.1, 0.2 s: the policy brakes; 0.3 s: a 2-step takeover; 0.5 s: another; moving resets the clock.
    assert executed == [-1.0, -1.0, 0.3, 0.3, 0.3, 0.3, -1.0, -1.0, -1.0]
    assert driver.takeovers == 2
    # No takeover where the expert itself holds the brake (yielding): the policy's hold is right there.
    label["now"] = brake
    for _ in range(5):
        driver.act(standing)
    assert driver.takeovers == 2
    with pytest.raises(ValueError, match="stall_takeover_s"):
        make_driver("dagger", str(embedded_checkpoint()), 0.0, stall_takeover_s=0.0)
    with pytest.raises(ValueError, match="dagger_stall_takeover_s"):
        RecordSettings(dagger_stall_takeover_s=1.0)


def test_dagger_settings_need_a_checkpoint(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="dagger_policy"):
        RecordSettings(driver="dagger")
    with pytest.raises(ValueError, match="dagger_expert_share"):
        RecordSettings(driver="dagger", dagger_policy="x", dagger_expert_share=2.0)
    with pytest.raises(FileNotFoundError, match="config.json"):
        make_driver("dagger", str(tmp_path), 0.0)


@pytest.fixture(scope="module")
def two_datasets(tmp_path_factory) -> tuple[Path, Path]:
    base = tmp_path_factory.mktemp("combine")
    expert = RecordSettings(
        episodes=2,
        max_steps=12,
        bev=True,
        cameras=False,
        driver="test_dataset_drivers:Creep",
        quality=KEEP_ALL,
    )
    a = base / "expert"
    record_dataset(expert, RecordOptions(repo_id="test/expert", root=a, workers=0, progress=False))
    b = base / "dagger"
    dagger = dataclasses.replace(_settings(0.0), episodes=2, max_steps=12, seed=100)
    record_dataset(dagger, RecordOptions(repo_id="test/dagger", root=b, workers=0, progress=False))
    return a, b


def test_combine_concatenates_frames_and_episode_records(two_datasets, tmp_path: Path) -> None:
    a, b = two_datasets
    out = combine_datasets([("test/expert", a), ("test/dagger", b)], "test/combined", tmp_path / "combined")
    assert validate_dataset(out).ok
    ds = LeRobotDataset("test/combined", root=out)
    src_a, src_b = LeRobotDataset("test/expert", root=a), LeRobotDataset("test/dagger", root=b)
    assert ds.meta.total_episodes == 4 and len(ds) == len(src_a) + len(src_b)
    assert np.array_equal(ds[len(src_a)][ACTION].numpy(), src_b[0][ACTION].numpy())
    eps = json.loads((out / "meta" / "parking_episodes.json").read_text())["episodes"]
    assert [e["episode_index"] for e in eps] == [0, 1, 2, 3]
    assert [e["source"] for e in eps] == ["test/expert"] * 2 + ["test/dagger"] * 2
    info = json.loads((out / "meta" / "parking_dataset.json").read_text())
    assert [c["settings"]["driver"] for c in info["combined_from"]] == [
        "test_dataset_drivers:Creep",
        "dagger",
    ]
    assert "DAgger" in (out / "README.md").read_text()


def test_combine_repeats_a_source_named_twice(two_datasets, tmp_path: Path) -> None:
    """A source listed k times is written k times (its episodes drawn k times as often by the shuffled sampler)."""
    a, b = two_datasets
    out = combine_datasets(
        [("test/expert", a), ("test/dagger", b), ("test/dagger", b)], "test/weighted", tmp_path / "weighted"
    )
    assert validate_dataset(out).ok
    ds, src_a, src_b = (
        LeRobotDataset(r, root=p) for r, p in (("test/weighted", out), ("test/expert", a), ("test/dagger", b))
    )
    assert ds.meta.total_episodes == 6 and len(ds) == len(src_a) + 2 * len(src_b)
    for copy in range(2):
        for i in range(len(src_b)):
            got = ds[len(src_a) + copy * len(src_b) + i]
            assert np.array_equal(got[ACTION].numpy(), src_b[i][ACTION].numpy())
            assert got["episode_index"].item() == 2 + 2 * copy + src_b[i]["episode_index"].item()
    eps = json.loads((out / "meta" / "parking_episodes.json").read_text())["episodes"]
    assert [e["source"] for e in eps] == ["test/expert"] * 2 + ["test/dagger"] * 4
    info = json.loads((out / "meta" / "parking_dataset.json").read_text())
    assert [c["repo_id"] for c in info["combined_from"]] == ["test/expert", "test/dagger", "test/dagger"]


def test_combine_refuses_bad_sources(two_datasets, tmp_path: Path, capsys) -> None:
    a, b = two_datasets
    with pytest.raises(CombineError, match="at least two"):
        combine_datasets([("test/expert", a)], "test/x", tmp_path / "x")
    broken = tmp_path / "broken"
    shutil.copytree(b, broken)
    (broken / "meta" / "parking_rig.json").unlink()
    with pytest.raises(CombineError, match="parking_rig.json"):
        combine_datasets([("test/expert", a), ("test/broken", broken)], "test/x", tmp_path / "x")
    bins = json.loads((broken / "meta" / "action_bins.json").read_text())
    (broken / "meta" / "parking_rig.json").write_text((a / "meta" / "parking_rig.json").read_text())
    (broken / "meta" / "action_bins.json").write_text(json.dumps({**bins, "steer": bins["steer"][1:]}))
    with pytest.raises(CombineError, match="action_bins"):
        combine_datasets([("test/expert", a), ("test/broken", broken)], "test/x", tmp_path / "x")
    # The CLI names the problem and exits non-zero.
    code = dataset_cli(["combine", "--root", str(tmp_path / "y"), "--repo-id", "t/y", "--sources", str(a)])
    assert code != 0 and "at least two" in capsys.readouterr().err


def test_replan_moving_reaches_the_labelling_expert_and_keeps_episodes_deterministic() -> None:
    """``--dagger-replan-moving`` sets the labeller's ``replan_while_moving`` (with its own re-plan budget); the
    same seed still gives the same episode, and without the option the labeller is the one of earlier rounds."""
    from lerobot_parkformer.dagger import DAGGER_MAX_REPLANS, DAGGER_MAX_REPLANS_MOVING

    settings = dataclasses.replace(_settings(0.0), dagger_replan_moving=True)
    driver = make_driver(
        settings.driver, settings.dagger_policy, 0.0, replan_while_moving=settings.dagger_replan_moving
    )
    assert driver.expert.config.replan_while_moving
    assert driver.expert.config.max_replans == DAGGER_MAX_REPLANS_MOVING
    plain = make_driver(settings.driver, settings.dagger_policy, 0.0)
    assert (
        not plain.expert.config.replan_while_moving and plain.expert.config.max_replans == DAGGER_MAX_REPLANS
    )
    a, _ = _episode(settings, seed=5, driver=driver)
    b, _ = _episode(settings, seed=5, driver=driver)
    for key in (OBS_STATE, ACTION, "observation.goal"):
        assert np.array_equal(_stack(a, key), _stack(b, key)), key
