"""The env through gymnasium's checker and through LeRobot's own config parser and factory."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import dataclass

import draccus
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from lerobot.envs.configs import EnvConfig
from lerobot.envs.factory import make_env
from lerobot.envs.utils import env_to_policy_features, preprocess_observation

import gym_parking
import lerobot_policy_parkformer  # noqa: F401  (registers the env type as LeRobot's discovery would)
from gym_parking.rig import CAMERA_NAMES


@pytest.mark.parametrize("gym_id", sorted(gym_parking.GYM_IDS.values()))
def test_gymnasium_env_checker(gym_id: str) -> None:
    env = gym.make(gym_id, image_size=64, bev=True, depth=True, bev_range=5.0, bev_resolution=0.25)
    check_env(env.unwrapped, skip_render_check=False)
    obs, _ = env.reset(seed=0)
    assert set(obs["pixels"]) == set(CAMERA_NAMES)
    assert obs["depth"].shape == (4, 64, 64) and obs["bev"].shape == (5, 40, 40)


def test_same_seed_same_images() -> None:
    a = gym.make("gym_parking/Perpendicular-v0", image_size=64)
    b = gym.make("gym_parking/Perpendicular-v0", image_size=64)
    oa, _ = a.reset(seed=7)
    ob, _ = b.reset(seed=7)
    for _ in range(15):
        act = np.array([0.4, 0.3, 0.0], dtype=np.float32)
        oa, *_ = a.step(act)
        ob, *_ = b.step(act)
    for cam in CAMERA_NAMES:
        assert np.array_equal(oa["pixels"][cam], ob["pixels"][cam])
    assert np.array_equal(a.render(), b.render())


@dataclass
class _Wrapper:
    env: EnvConfig


def test_lerobot_parses_env_type_parking() -> None:
    cfg = draccus.parse(
        _Wrapper, args=["--env.type=parking", "--env.task=Parallel-v0", "--env.image_size=64"]
    )
    assert cfg.env.type == "parking" and cfg.env.gym_id == "gym_parking/Parallel-v0"
    feats = env_to_policy_features(cfg.env)
    assert feats["observation.images.front"].shape == (3, 64, 64)
    assert feats["observation.state"].shape == (4,)
    assert feats["observation.pedestrians"].shape == (4, 10, 7)
    with pytest.raises(Exception) as err:
        draccus.parse(_Wrapper, args=["--env.type=parking", "--env.task=Diagonal-v0"])
    # draccus wraps the config's ValueError; the user sees its message in the chained cause.
    assert "Unknown parking task 'Diagonal-v0'" in str(err.value.__cause__)


@pytest.mark.parametrize("use_async", [False, True])
def test_lerobot_factory_builds_vector_envs(use_async: bool) -> None:
    cfg = draccus.parse(_Wrapper, args=["--env.type=parking", "--env.image_size=64"]).env
    envs = make_env(cfg, n_envs=2, use_async_envs=use_async)
    vec = envs["parking"][0]
    try:
        obs, _ = vec.reset(seed=[0, 1])
        batch = preprocess_observation(obs)
        for cam in CAMERA_NAMES:
            t = batch[f"observation.images.{cam}"]
            assert t.shape == (2, 3, 64, 64) and 0.0 <= float(t.min()) and float(t.max()) <= 1.0
        assert batch["observation.state"].shape == (2, 4)
        assert batch["observation.goal"].shape == (2, 3)
        assert batch["observation.pedestrians"].shape == (2, 4, 10, 7)
        obs, reward, terminated, truncated, info = vec.step(np.zeros((2, 3), dtype=np.float32))
        assert reward.shape == (2,)
        assert "is_success" in info
    finally:
        vec.close()


def test_plugin_discovery_finds_the_env_type_without_flags() -> None:
    """LeRobot's own discovery (by distribution name prefix) must register `parking` in a fresh interpreter."""
    code = (
        "from lerobot.utils.import_utils import register_third_party_plugins\n"
        "register_third_party_plugins()\n"
        "from lerobot.envs.configs import EnvConfig\n"
        "assert 'parking' in EnvConfig.get_known_choices(), EnvConfig.get_known_choices().keys()\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "ok" in out.stdout, out.stderr[-2000:]
