"""Run one row of the benchmark over the protocol's runs and return per-run records.

Three ways in:

- ``run_expert``: the scripted expert through ``gym.make("gym_parking/...")`` directly (privileged state), one env
  per worker process.
- ``run_policy``: a LeRobot policy checkpoint through the same env code, with batched inference of our own. It
  mirrors ``lerobot-eval``'s ``rollout`` step for step (``make_policy`` + ``make_pre_post_processors`` from the
  checkpoint with the same overrides, ``make_env_pre_post_processors``, ``preprocess_observation``, the ``task`` key,
  ``policy.reset()`` once per batch, ``select_action`` under ``torch.inference_mode``), but resets each env of the
  batch with its own run's ``seed``, ``target_slot`` and ``start_pose`` (a gymnasium vector env passes one
  ``options`` dict to every sub-env, so we hold the envs ourselves). An env that finished is frozen (its action is
  ignored) until the whole batch is done, so a policy's action queue stays aligned with its batch.
- ``run_lerobot_eval``: the real ``lerobot-eval`` CLI in a subprocess; parses its ``eval_info.json``. lerobot-eval
  draws the slot and start pose from the seed (env's own sampler on the ``eval`` split), so it is a cross-check of
  the success rate under the same env and policy code, not the fixed protocol.
"""

from __future__ import annotations

import json
import logging
import multiprocessing as mp
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .metrics import RunRecord
from .protocol import GYM_TASKS, Run

logger = logging.getLogger(__name__)

GYM_IDS = {"perpendicular": "gym_parking/Perpendicular-v0", "parallel": "gym_parking/Parallel-v0"}


@dataclass
class RowSpec:
    """One row of the table."""

    name: str
    kind: str
    """``expert`` or ``policy``."""
    policy_path: str | None = None
    training_budget: str | None = None
    """Free text, e.g. '20k steps x batch 32 (CPU, 3.1 h)'; read from the checkpoint's train_config.json if None."""
    expert_kwargs: dict = field(default_factory=dict)


def make_record(env, run: Run, info: dict, truncated: bool, steps: int, latencies: list[float]) -> RunRecord:
    u = env.unwrapped
    t = u.scene.target
    term = info.get("termination") or ("timeout" if truncated else None)
    return RunRecord(
        scenario=run.scenario,
        target_slot=int(info.get("target_slot", run.target_slot)),
        start_pose_index=run.start_pose_index,
        repetition=run.repetition,
        seed=run.seed,
        termination=term,
        position_error=float(info["position_error"]),
        orientation_error=float(info["orientation_error"]),
        longitudinal_error=float(info["longitudinal_error"]),
        lateral_error=float(info["lateral_error"]),
        elapsed_time=float(info["elapsed_time"]),
        steps=steps,
        final_pose=(float(u.ego.x), float(u.ego.y), float(u.ego.yaw)),
        slot_pose=(float(t.x), float(t.y), float(t.yaw)),
        collided_with=list(info.get("collided_with", [])),
        latency_ms=latencies,
        start_pose=tuple(run.start_pose),
    )


def _check_run(env, run: Run) -> None:
    u = env.unwrapped
    assert u.scene.target.index == run.target_slot, (u.scene.target.index, run.target_slot)
    assert abs(u.ego.x - run.start_pose[0]) < 1e-6 and abs(u.ego.y - run.start_pose[1]) < 1e-6


# ============================================================================================== expert
def make_expert(**kwargs):
    """The scripted expert (``gym_parking.expert.ParkingExpert``). A ``config`` given as a dict (the benchmark's
    ``--expert-kwargs`` JSON) replaces fields of the default ``ExpertConfig`` (``expert_config_from_dict``)."""
    from gym_parking.expert.expert import ParkingExpert, expert_config_from_dict

    if isinstance(kwargs.get("config"), dict):
        kwargs["config"] = expert_config_from_dict(kwargs["config"])
    return ParkingExpert(**kwargs)


_WORKER_ENVS: dict = {}


def _expert_env(scenario: str, video: bool, env_kwargs: dict):
    import gymnasium as gym

    import gym_parking  # noqa: F401

    key = (scenario, video, json.dumps(env_kwargs, sort_keys=True))
    if key not in _WORKER_ENVS:
        kw = dict(env_kwargs)
        if video:
            kw.setdefault("render_mode", "rgb_array")
            kw.setdefault("render_cameras_in_view", True)
            kw.setdefault("render_size", 384)
        else:
            kw["render_mode"] = None
        _WORKER_ENVS[key] = gym.make(GYM_IDS[scenario], **kw)
    return _WORKER_ENVS[key]


def run_expert_one(
    run: Run, env_kwargs: dict | None = None, expert_kwargs: dict | None = None, video_path: str | None = None
) -> RunRecord:
    """One protocol run driven by the expert; writes an mp4 to ``video_path`` if given."""
    env_kwargs = {"use_cameras": False, **(env_kwargs or {})}
    if video_path:
        env_kwargs["use_cameras"] = True
    env = _expert_env(run.scenario, bool(video_path), env_kwargs)
    expert = make_expert(**(expert_kwargs or {}))
    obs, info = env.reset(seed=run.seed, options=run.reset_options())
    _check_run(env, run)
    t_setup = time.perf_counter()
    expert.reset(env.unwrapped)
    setup_ms = 1000.0 * (time.perf_counter() - t_setup)
    frames = []
    latencies: list[float] = []
    steps, truncated = 0, False
    if video_path:
        from .viz import env_frame, expert_planned_path

        frames.append(env_frame(env, expert_planned_path(expert), label="expert"))
    while True:
        t0 = time.perf_counter()
        action = np.asarray(expert.act(obs), dtype=np.float32)
        latencies.append(1000.0 * (time.perf_counter() - t0))
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
        if video_path:
            frames.append(env_frame(env, expert_planned_path(expert), controls=action[None], label="expert"))
        if terminated or truncated:
            break
    if video_path:
        from .viz import put_lines, write_mp4

        put_lines(frames[-1], [f"END: {info.get('termination')}"], (6, 60), 0.7)
        frames.extend([frames[-1]] * 10)
        write_mp4(video_path, frames, env.unwrapped.metadata["render_fps"])
    rec = make_record(env, run, info, truncated, steps, latencies)
    rec.setup_ms = setup_ms
    return rec


def _expert_task_full(args: tuple) -> RunRecord:
    run, env_kwargs, expert_kwargs, video_path = args
    return run_expert_one(run, env_kwargs, expert_kwargs, video_path)


def _worker_init(parent_pid: int | None = None) -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if parent_pid is not None:  # a pool worker: do not outlive the benchmark (see exit_with_parent)
        from lerobot_parkformer.procutil import exit_with_parent

        exit_with_parent(parent_pid)
    try:
        import cv2

        cv2.setNumThreads(1)
    except ImportError:
        pass


def run_expert(
    runs: list[Run],
    workers: int = 1,
    env_kwargs: dict | None = None,
    expert_kwargs: dict | None = None,
    video_runs: dict[int, str] | None = None,
    progress: Callable[[int, int, RunRecord], None] | None = None,
) -> list[RunRecord]:
    """All ``runs`` with the expert, ``workers`` processes. ``video_runs``: run index -> mp4 path."""
    video_runs = video_runs or {}
    tasks = [(r, env_kwargs or {}, expert_kwargs or {}, video_runs.get(i)) for i, r in enumerate(runs)]
    out: list[RunRecord] = []
    if workers <= 1:
        _worker_init()
        for i, t in enumerate(tasks):
            rec = _expert_task_full(t)
            out.append(rec)
            if progress:
                progress(i + 1, len(tasks), rec)
        return out
    ctx = mp.get_context("forkserver")
    with ctx.Pool(workers, initializer=_worker_init, initargs=(os.getpid(),)) as pool:
        for i, rec in enumerate(pool.imap(_expert_task_full, tasks, chunksize=1)):
            out.append(rec)
            if progress:
                progress(i + 1, len(tasks), rec)
    return out


# ============================================================================================== policy
@dataclass
class LoadedPolicy:
    policy: Any
    preprocessor: Any
    postprocessor: Any
    env_preprocessor: Any
    env_postprocessor: Any
    env_cfg: Any
    path: str


def env_config_for(policy_path: str | Path, scenario: str, **overrides):
    """The ``parking`` EnvConfig a checkpoint was trained with (its train_config.json ``env`` block, if any),
    for ``scenario``, with the eval split; else the defaults with the image size and BEV the policy's inputs need.
    """
    from gym_parking.features import BEV_GT_SPEC
    from lerobot_parkformer.env_config import ParkingEnvConfig

    fields = {}
    tc = Path(policy_path) / "train_config.json"
    if tc.exists():
        env = json.loads(tc.read_text()).get("env") or {}
        if env.get("type") == "parking":
            allowed = set(ParkingEnvConfig.__dataclass_fields__) - {
                "features",
                "features_map",
                "type",
                "task",
            }
            fields = {k: v for k, v in env.items() if k in allowed}
    cfg_json = Path(policy_path) / "config.json"
    if cfg_json.exists():
        pc = json.loads(cfg_json.read_text())
        feats = pc.get("input_features") or {}
        for key, ft in feats.items():
            if key.startswith("observation.images.") and "image_size" not in fields:
                fields["image_size"] = int(ft["shape"][-1])
            if key == "observation.bev":
                fields["bev"] = True
                if "bev_range" not in fields and pc.get("bev_x_max") is not None:
                    fields["bev_range"] = float(pc["bev_x_max"])
                if "bev_resolution" not in fields and pc.get("bev_resolution") is not None:
                    fields["bev_resolution"] = float(pc["bev_resolution"])
                if "bev_resolution" not in fields and ft.get("shape"):
                    # A policy that does not name its grid (ACT trained on a dataset with the raster): the
                    # grid of its input feature, which always spans the default extent (gym_parking.features).
                    extent = 2.0 * fields.get("bev_range", BEV_GT_SPEC.x_max)
                    fields["bev_resolution"] = extent / int(ft["shape"][-1])
    fields["slot_split"] = "all"  # the protocol names each run's slot itself
    fields.update(overrides)
    return ParkingEnvConfig(task=GYM_TASKS[scenario], **fields)


def load_policy(
    policy_path: str | Path, scenario: str, device: str | None = None, **env_overrides
) -> LoadedPolicy:
    """Load a checkpoint the way lerobot-eval does (config from the path, make_policy, processors + overrides)."""
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.envs import make_env_pre_post_processors
    from lerobot.policies import make_policy, make_pre_post_processors
    from lerobot.utils.import_utils import register_third_party_plugins

    import lerobot_policy_parkformer  # noqa: F401  (registers parkformer and parking, as plugin discovery would)

    register_third_party_plugins()
    env_cfg = env_config_for(policy_path, scenario, **env_overrides)
    cfg = PreTrainedConfig.from_pretrained(str(policy_path))
    cfg.pretrained_path = Path(policy_path)
    if device:
        cfg.device = device
    policy = make_policy(cfg=cfg, env_cfg=env_cfg, rename_map={})
    policy.eval()
    pre_over = {
        "device_processor": {"device": str(policy.config.device)},
        "rename_observations_processor": {"rename_map": {}},
    }
    pre, post = make_pre_post_processors(
        policy_cfg=cfg, pretrained_path=cfg.pretrained_path, preprocessor_overrides=pre_over
    )
    env_pre, env_post = make_env_pre_post_processors(env_cfg=env_cfg, policy_cfg=cfg)
    return LoadedPolicy(policy, pre, post, env_pre, env_post, env_cfg, str(policy_path))


def _stack_obs(obs_list: list[dict]) -> dict:
    out: dict[str, Any] = {}
    for key, val in obs_list[0].items():
        if isinstance(val, dict):
            out[key] = {k: np.stack([o[key][k] for o in obs_list]) for k in val}
        else:
            out[key] = np.stack([np.asarray(o[key]) for o in obs_list])
    return out


def run_policy(
    lp: LoadedPolicy,
    runs: list[Run],
    batch_size: int = 8,
    video_runs: dict[int, str] | None = None,
    progress: Callable[[int, int, RunRecord], None] | None = None,
) -> list[RunRecord]:
    """All ``runs`` (one scenario) with a loaded policy, ``batch_size`` envs per batch."""
    import gymnasium as gym
    import torch
    from lerobot.envs import preprocess_observation
    from lerobot.utils.constants import ACTION

    import gym_parking  # noqa: F401

    video_runs = video_runs or {}
    cfg = lp.env_cfg
    n_envs = min(batch_size, len(runs))
    envs = [
        gym.make(cfg.gym_id, disable_env_checker=cfg.disable_env_checker, **cfg.gym_kwargs)
        for _ in range(n_envs)
    ]
    max_steps = int(cfg.episode_length)
    records: list[RunRecord | None] = [None] * len(runs)
    done_count = 0
    policy = lp.policy
    try:
        for b0 in range(0, len(runs), n_envs):
            batch = list(range(b0, min(b0 + n_envs, len(runs))))
            benvs = envs[: len(batch)]
            policy.reset()
            # A sampling policy (ParkFormer's decoding="sample") draws from torch's global RNG: seeding it per
            # batch from the batch's first run makes a row's runs repeat bit for bit.
            torch.manual_seed(runs[batch[0]].seed)
            obs_list, infos = [], []
            for env, ri in zip(benvs, batch, strict=True):
                o, inf = env.reset(seed=runs[ri].seed, options=runs[ri].reset_options())
                _check_run(env, runs[ri])
                obs_list.append(o)
                infos.append(inf)
            active = [True] * len(batch)
            steps = [0] * len(batch)
            lat: list[list[float]] = [[] for _ in batch]
            vids = {j: _VideoState(video_runs[ri]) for j, ri in enumerate(batch) if ri in video_runs}
            # Pictures explain only the filmed rows (a whole batch would cost ACT a chunk per env and step).
            filmed = sorted(vids)
            for j, vs in vids.items():
                vs.capture_world(benvs[j])
            for _step in range(max_steps):
                observation = preprocess_observation(_stack_obs(obs_list))
                observation["task"] = [e.unwrapped.task_description for e in benvs]
                observation = lp.env_preprocessor(observation)
                observation = lp.preprocessor(observation)
                t0 = time.perf_counter()
                with torch.inference_mode():
                    action = policy.select_action(observation)
                action = lp.postprocessor(action)
                action = lp.env_postprocessor({ACTION: action})[ACTION]
                action_np = action.to("cpu").numpy()
                dt_ms = 1000.0 * (time.perf_counter() - t0)
                assert action_np.ndim == 2, "Action dimensions should be (batch, action_dim)"
                if vids:
                    extra = _explain(lp, _select_rows(observation, filmed))
                for j, env in enumerate(benvs):
                    if not active[j]:
                        continue
                    lat[j].append(dt_ms)
                    if j in vids:
                        vids[j].frame_before_step(env, lp, extra, filmed.index(j), action_np[j])
                    o, _, term, trunc, inf = env.step(action_np[j])
                    steps[j] += 1
                    obs_list[j] = o
                    if term or trunc:
                        active[j] = False
                        rec = make_record(env, runs[batch[j]], inf, bool(trunc), steps[j], lat[j])
                        records[batch[j]] = rec
                        done_count += 1
                        if j in vids:
                            vids[j].finish(env, inf)
                        if progress:
                            progress(done_count, len(runs), rec)
                    elif j in vids:
                        vids[j].capture_world(env)
                if not any(active):
                    break
            for j, env in enumerate(benvs):  # cut off by max_steps without the env ending the run
                if active[j]:
                    inf = env.unwrapped._info("timeout")
                    rec = make_record(env, runs[batch[j]], inf, True, steps[j], lat[j])
                    records[batch[j]] = rec
                    done_count += 1
                    if j in vids:
                        vids[j].finish(env, inf)
    finally:
        for env in envs:
            env.close()
    return [r for r in records if r is not None]


def _select_rows(observation: dict, rows: list[int]) -> dict:
    """The batch rows ``rows`` of a preprocessed observation (tensors / arrays along dim 0, lists by item)."""
    out: dict[str, Any] = {}
    for key, val in observation.items():
        if hasattr(val, "shape") and len(val.shape) > 0:
            out[key] = val[rows]
        elif isinstance(val, list):
            out[key] = [val[i] for i in rows]
        else:
            out[key] = val
    return out


def _explain(lp: LoadedPolicy, observation: dict) -> dict:
    """The policy's predicted controls and (ParkFormer) attention / pedestrian predictions, CPU numpy."""
    import torch

    out: dict[str, Any] = {}
    pol = lp.policy
    try:
        # fork_rng: a sampling policy's pictures must not draw from the RNG that its driving draws from, or the
        # filmed runs (and every later run of the batch) would depend on the number of videos.
        with torch.random.fork_rng(devices=[]), torch.inference_mode():
            if hasattr(pol, "explain"):
                ex = pol.explain(observation)
                for k, v in ex.items():
                    out[k] = None if v is None else v.detach().float().cpu().numpy()
                chunk = ex.get("actions")
            else:
                chunk = pol.predict_action_chunk(observation)
            if chunk is not None:
                out["actions"] = lp.postprocessor(chunk).detach().float().cpu().numpy()
    except Exception as err:  # noqa: BLE001 - pictures must never break the benchmark
        logger.warning("explain/predict_action_chunk failed for the video: %s", err)
    return out


class _VideoState:
    """Frames of one video run; the pedestrian panel needs true futures, so frames are composed at the end."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.steps: list[dict] = []
        self.ped_world: list[np.ndarray] = []
        self.fps = 10

    def capture_world(self, env) -> None:
        from .viz import tracker_world_positions

        self.ped_world.append(tracker_world_positions(env))

    def frame_before_step(self, env, lp: LoadedPolicy, extra: dict, j: int, action: np.ndarray) -> None:
        from .viz import bev_panel, env_frame, rollout_controls

        u = env.unwrapped
        chunk = extra.get("actions")
        chunk_j = chunk[j] if chunk is not None and chunk.ndim == 3 else action[None]
        path = rollout_controls(env, chunk_j)
        top = env_frame(env, path, path_colour=(230, 60, 230), controls=chunk_j, label=Path(lp.path).name)
        rec = {"top": top, "pose": (u.ego.x, u.ego.y, u.ego.yaw), "t": len(self.ped_world) - 1}
        att = extra.get("goal_attention_mean")
        ped = extra.get("pedestrian_prediction")
        if "bev_extent" in extra or att is not None or ped is not None:
            ext = extra.get("bev_extent")
            if ext is None:
                ext = np.array([-10.0, 10.0, -10.0, 10.0])
            rec["bev_args"] = dict(
                extent=tuple(np.asarray(ext).reshape(-1)[:4]),
                attention=None if att is None else att[j],
                ped_pred=None if ped is None else ped[j],
                ped_present=None
                if extra.get("pedestrian_present") is None
                else extra["pedestrian_present"][j],
            )
            # The GT BEV must be drawn now (it is of the current world state).
            rec["bev_img"] = bev_panel(env, top.shape[0], **rec["bev_args"])
        self.steps.append(rec)
        self.fps = u.metadata.get("render_fps", 10)

    def finish(self, env, info: dict) -> None:
        from .viz import env_frame, hstack_frames, put_lines, true_pedestrian_future, write_mp4

        self.capture_world(env)
        frames = []
        for rec in self.steps:
            parts = [rec["top"]]
            if "bev_img" in rec:
                img = rec["bev_img"]
                ped = rec["bev_args"]["ped_pred"]
                if ped is not None:
                    fut = true_pedestrian_future(self.ped_world, rec["t"], ped.shape[1], rec["pose"])
                    img = _overlay_true_future(img, fut, rec["bev_args"]["extent"])
                parts.append(img)
            frames.append(hstack_frames(parts))
        last = env_frame(env, None, label=f"END: {info.get('termination')}")
        if frames and frames[0].shape[1] > last.shape[1]:
            last = hstack_frames(
                [last, np.zeros((last.shape[0], frames[0].shape[1] - last.shape[1], 3), np.uint8)]
            )
        put_lines(last, [f"END: {info.get('termination')}"], (6, 60), 0.7)
        frames.extend([last] * 10)
        write_mp4(self.path, frames, self.fps)


def _overlay_true_future(img: np.ndarray, fut: np.ndarray, extent) -> np.ndarray:
    import cv2

    from gym_parking.rig import BevSpec

    from .viz import ego_to_bev_pixel

    x0, x1, y0, y1 = (float(v) for v in extent)
    spec = BevSpec(x0, x1, y0, y1, (x1 - x0) / 200.0)
    scale = img.shape[0] / spec.shape[0]
    img = img.copy()
    for k in range(fut.shape[0]):
        for p in ego_to_bev_pixel(fut[k], spec, scale):
            if np.all(np.isfinite(p)):
                cv2.drawMarker(
                    img, (int(p[0]), int(p[1])), (255, 255, 255), cv2.MARKER_CROSS, 7, 1, cv2.LINE_AA
                )
    return img


def training_budget_of(policy_path: str | Path) -> str | None:
    """'<steps> steps x batch <b>' from a checkpoint's train_config.json (the dataset's repo id appended), and
    '; fine-tuned from <path>' where that run started from other weights (``policy.pretrained_path``): the steps are
    the last run's only, so a fine-tune's row names the network it continued rather than pass for a short run."""
    tc = Path(policy_path) / "train_config.json"
    if not tc.exists():
        return None
    cfg = json.loads(tc.read_text())
    step_dir = Path(policy_path).parent.name
    steps = int(step_dir) if step_dir.isdigit() else cfg.get("steps")
    ds = (cfg.get("dataset") or {}).get("repo_id")
    parent = (cfg.get("policy") or {}).get("pretrained_path")
    return (
        f"{steps} steps x batch {cfg.get('batch_size')}"
        + (f" on {ds}" if ds else "")
        + (f"; fine-tuned from {parent}" if parent else "")
    )


TEST_TIME_RULE_OPTIONS = (
    "pedestrian_guard_unstall_steps",
    "pedestrian_guard_pullaway_check_m",
    "pedestrian_guard_lookahead_m",
)
"""Options of ``pedestrian_guard`` a row's label names when they are on (non-zero)."""
OBSTACLE_BRAKE_OPTIONS = ("obstacle_brake_margin_m", "obstacle_brake_reaction_s", "obstacle_brake_extra_m")
"""Settings of ``obstacle_brake`` a row's label names (the config's defaults where its ``config.json`` has none)."""
PARK_HOLD_OPTIONS = ("park_hold_radius_m", "park_hold_yaw_deg", "park_hold_speed")
"""Settings of ``park_hold`` a row's label names (the config's defaults where its ``config.json`` has none)."""
OBSTACLE_SLOW_OPTIONS = ("obstacle_slow_lookahead_m", "obstacle_slow_margin_m", "obstacle_slow_goal_radius_m")
"""Settings of ``obstacle_slow_speed`` a row's label names (the config's defaults where its ``config.json`` has
none)."""
STEER_MEAN_OPTIONS = {
    "steer_mean_window": None,
    "steer_mean_lock_snap": None,
    "steer_mean_when_standing": True,
    "steer_mean_in_forward": True,
}
"""Options of ``decoding="steer_mean"`` with their defaults: a row's label names those set otherwise."""


def guard_rule_of(policy_path: str | Path) -> str | None:
    """The test-time rule a checkpoint's ``config.json`` puts on top of its network, as text (e.g.
    ``"pedestrian_guard='arc_resume', unstall_steps=10"``); None where the network drives alone.

    A table marks such a row, so that a rule (not in the paper) is never read as ParkFormer itself."""
    cfg = json.loads((Path(policy_path) / "config.json").read_text())
    parts = []
    guard = cfg.get("pedestrian_guard") or "none"
    if guard != "none":
        parts.append(f"pedestrian_guard={guard!r}")
        parts += [
            f"{k.removeprefix('pedestrian_guard_')}={cfg[k]}" for k in TEST_TIME_RULE_OPTIONS if cfg.get(k)
        ]
    from ..configuration_parkformer import ParkformerConfig

    if cfg.get("obstacle_brake"):
        parts.append("obstacle_brake=True")
        parts += [
            f"{k.removeprefix('obstacle_')}={cfg.get(k, getattr(ParkformerConfig, k))}"
            for k in OBSTACLE_BRAKE_OPTIONS
        ]
        if cfg.get("obstacle_brake_pedal_aware"):
            parts.append("brake_pedal_aware=True")
    if cfg.get("obstacle_slow_speed"):
        parts.append(f"obstacle_slow_speed={cfg['obstacle_slow_speed']}")
        parts += [
            f"slow_{k.removeprefix('obstacle_slow_')}={cfg.get(k, getattr(ParkformerConfig, k))}"
            for k in OBSTACLE_SLOW_OPTIONS
        ]
    if cfg.get("park_hold"):
        parts.append("park_hold=True")
        parts += [
            f"hold_{k.removeprefix('park_hold_')}={cfg.get(k, getattr(ParkformerConfig, k))}"
            for k in PARK_HOLD_OPTIONS
        ]
        if cfg.get("park_hold_late_steps"):
            parts.append(f"hold_late_steps={cfg['park_hold_late_steps']}")
            late_yaw = cfg.get("park_hold_late_yaw_deg", ParkformerConfig.park_hold_late_yaw_deg)
            parts.append(f"hold_late_yaw_deg={late_yaw}")
    return ", ".join(parts) or None


def hand_made_inputs_of(policy_path: str | Path) -> str | None:
    """The inputs a checkpoint's ``config.json`` gives its network beyond the paper's, as text (e.g.
    ``"arc_hazard_input=True, arc_hazard_lr_scale=30.0"``); None where it has the paper's inputs only.

    A table marks such a row, as it marks a test-time rule: a hand-made feature is not ParkFormer itself."""
    cfg = json.loads((Path(policy_path) / "config.json").read_text())
    if not cfg.get("arc_hazard_input"):
        return None
    parts = ["arc_hazard_input=True"]
    if cfg.get("arc_hazard_lr_scale", 1.0) != 1.0:
        parts.append(f"arc_hazard_lr_scale={cfg['arc_hazard_lr_scale']}")
    return ", ".join(parts)


def decoding_of(policy_path: str | Path) -> str | None:
    """How a checkpoint's ``config.json`` decodes its tokens where that is not the paper's greedy arg-max of the
    network alone, as text (e.g. ``"mirror_ensemble=True on perpendicular"``, ``"decoding='pedal_mass'"`` or the
    members of a deep ensemble, ``"ensemble_paths=[...]"``); None otherwise.

    A table marks such a row: the network is ParkFormer's, the decoding is not the paper's."""
    cfg = json.loads((Path(policy_path) / "config.json").read_text())
    parts = []
    if (cfg.get("decoding") or "greedy") != "greedy":
        parts.append(f"decoding={cfg['decoding']!r}")
    if cfg.get("decoding") == "steer_mean":
        parts += [
            f"{k}={cfg[k]}" for k, default in STEER_MEAN_OPTIONS.items() if cfg.get(k, default) != default
        ]
    if cfg.get("pedal_mean_moving"):
        parts.append("pedal_mean_moving=True")
        if cfg.get("pedal_mean_throttle_only"):
            parts.append("pedal_mean_throttle_only=True")
    if cfg.get("steer_lead_steps"):
        parts.append(f"steer_lead_steps={cfg['steer_lead_steps']}")
    if cfg.get("mirror_ensemble"):
        scenarios = cfg.get("mirror_ensemble_scenarios") or ["perpendicular"]  # the option's default
        parts.append(f"mirror_ensemble=True on {'+'.join(scenarios)}")
    if cfg.get("ensemble_paths"):
        parts.append(f"ensemble_paths={cfg['ensemble_paths']}")
    return ", ".join(parts) or None


# ============================================================================================== lerobot-eval
def lerobot_eval_command(
    policy_path: str | Path,
    scenario: str,
    output_dir: str | Path,
    n_episodes: int = 4,
    batch_size: int = 2,
    device: str = "cpu",
    seed: int = 1000,
    extra_args: Iterable[str] = (),
) -> list[str]:
    exe = Path(sys.executable).with_name("lerobot-eval")
    extra_args = list(extra_args)
    given = {a.split("=", 1)[0] for a in extra_args}
    # lerobot-eval builds the env from its own defaults: pass what the checkpoint needs (image size, BEV).
    env_cfg = env_config_for(policy_path, scenario)
    env_args = []
    for key in ("image_size", "bev", "bev_range", "bev_resolution", "depth", "max_pedestrians"):
        flag = f"--env.{key}"
        if flag not in given:
            val = getattr(env_cfg, key)
            env_args.append(f"{flag}={str(val).lower() if isinstance(val, bool) else val}")
    return [
        str(exe) if exe.exists() else "lerobot-eval",
        f"--policy.path={policy_path}",
        "--env.type=parking",
        f"--env.task={GYM_TASKS[scenario]}",
        f"--eval.n_episodes={n_episodes}",
        f"--eval.batch_size={batch_size}",
        f"--policy.device={device}",
        f"--seed={seed}",
        f"--output_dir={output_dir}",
        *env_args,
        *extra_args,
    ]


def run_lerobot_eval(
    policy_path: str | Path,
    scenario: str,
    output_dir: str | Path,
    n_episodes: int = 4,
    batch_size: int = 2,
    device: str = "cpu",
    seed: int = 1000,
    extra_args: Iterable[str] = (),
    timeout: float | None = None,
) -> dict:
    """Run the real ``lerobot-eval`` and return its parsed ``eval_info.json`` plus per-episode successes.

    Returns:
        {"command": [...], "pc_success": float, "successes": [bool], "seeds": [int], "video_paths": [...],
         "eval_info": <the whole file>}.
    """
    output_dir = Path(output_dir)
    cmd = lerobot_eval_command(
        policy_path, scenario, output_dir, n_episodes, batch_size, device, seed, extra_args
    )
    env = {**os.environ, "HF_HUB_OFFLINE": os.environ.get("HF_HUB_OFFLINE", "1")}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if proc.returncode != 0:
        raise RuntimeError(
            f"lerobot-eval failed ({proc.returncode}): {' '.join(cmd)}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
        )
    info = json.loads((output_dir / "eval_info.json").read_text())
    successes: list[bool] = []
    for task in info.get("per_task", []):
        successes.extend(bool(s) for s in task["metrics"]["successes"])
    return {
        "command": cmd,
        "pc_success": info["overall"]["pc_success"],
        "n_episodes": info["overall"]["n_episodes"],
        "successes": successes,
        "seeds": list(range(seed, seed + len(successes))),
        "video_paths": info["overall"].get("video_paths", []),
        "eval_info": info,
    }
