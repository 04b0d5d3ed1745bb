"""Does the expert's plan explain its standing waits? The standing-information probe with the plan's features.

``bench/standing_info_probe.py`` found that a classifier given what a ParkFormer network is given (ego state, goal,
walkers) tells the expert's standing pull-aways from its standing holds only to a held-out ROC AUC of about 0.8.
The expert's hold is decided by its pedestrian guard on its own plan's swept path, with a hysteresis of clear steps
(``PedestrianGuard.must_hold``), and by its tracker at segment starts. This probe drives episodes itself (no dataset
is read or written), the way ``parking-dataset record --dagger`` does (a checkpoint drives, a share of the steps
executed by the expert, every frame labelled by the expert; or the expert alone), records at every step what the
network sees and what the labelling expert's plan holds, and fits the same classifier on the standing frames after
moving (``yield_probe.standing_groups``) with the feature sets of the standing-information probe plus

- the plan: 12 points of the planned rear-axle path over the guard's 6 m lookahead (ego-frame position, heading
  and driving direction of each, the time the expert forecasts to reach it), the planned gear and curvature now;
- the plan and the guard's state: whether a walker is predicted on the path the guard checks now
  (``PedestrianGuard.hazard``; the plan's, unless ``--yield-path`` says otherwise) and the guard's count of clear
  steps before this one (its hysteresis).

A held-out AUC near 1 with the plan says the wait is a function of the plan that the network does not see; one that
stays near the walkers-only figure says the label's noise lies elsewhere. The labels' reasons on the standing frames
(``ParkingExpert.last_reason``) are counted too.

    HF_HUB_OFFLINE=1 OMP_NUM_THREADS=1 python bench/plan_info_probe.py \\
        --driver lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --episodes 200 --output out.json
"""

from __future__ import annotations

import argparse
import importlib.util
import itertools
import json
import math
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from gym_parking.expert.controller import YIELD_PATHS


def _load(name: str) -> Any:
    spec = importlib.util.spec_from_file_location(name, Path(__file__).resolve().parent / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


standing_info_probe = _load("standing_info_probe")
yield_probe = standing_info_probe.yield_probe

PLAN_POINTS = 12
"""Points of the planned path in the plan features (evenly spaced over the guard's lookahead)."""
PLAN_FEATURE_SETS = ("walkers now + plan", "walkers now + plan + guard state")
PLAN_WIDTH = PLAN_POINTS * 6 + 3
"""Plan features per frame: per point (x, y, cos, sin of the heading, direction, forecast time); then planned
reverse, curvature now, and whether a plan is followed at all."""
GUARD_WIDTH = 2
"""Guard features per frame: hazard now, clear steps before this one (capped at the guard's ``clear_steps``)."""


def plan_features(expert: Any, obs: dict[str, Any]) -> np.ndarray:
    """The labelling expert's plan after ``expert.act(obs)``, in the ego-centre frame -> (PLAN_WIDTH,) float32
    (zeros with the last entry 0 when it follows no plan or has driven it to the end)."""
    from gym_parking.expert.expert import ego_pose_from_obs

    out = np.zeros(PLAN_WIDTH, dtype=np.float32)
    tr = expert.tracker
    if tr is None or tr.finished:
        return out
    speed = float(obs["agent_pos"][0])
    cx, cy, cyaw = ego_pose_from_obs(obs, *expert.slot)
    lookahead = expert.config.yielding.lookahead
    idx, times = tr.forecast(speed, lookahead)
    path = tr.path
    s0 = float(path.s[tr.idx])
    # Evenly spaced distances ahead, each taken at the nearest sample not before it (the last one past the path's
    # end stays at the end); times interpolated along the forecast's samples.
    targets = s0 + np.linspace(lookahead / PLAN_POINTS, lookahead, PLAN_POINTS)
    j = np.minimum(np.searchsorted(path.s, targets), len(path.s) - 1)
    t = np.interp(path.s[j], path.s[idx], times)
    c, s = math.cos(cyaw), math.sin(cyaw)
    dx, dy = path.x[j] - cx, path.y[j] - cy
    rel_yaw = path.yaw[j] - cyaw
    pts = np.stack(
        [c * dx + s * dy, -s * dx + c * dy, np.cos(rel_yaw), np.sin(rel_yaw), path.direction[j], t], 1
    )
    out[: PLAN_POINTS * 6] = pts.reshape(-1)
    out[-3] = float(path.direction[tr.idx] < 0)
    out[-2] = float(path.curvature[tr.idx])
    out[-1] = 1.0
    return out


def guard_features(expert: Any, obs: dict[str, Any], label: np.ndarray, clear_before: int) -> np.ndarray:
    """Whether the guard sees a walker on the path it checks now (``YieldConfig.path``; for ``arc`` the label's
    gear), and its clear-step count before this step -> (2,)."""
    from gym_parking.expert.expert import ego_pose_from_obs
    from gym_parking.expert.geometry import centre_to_rear

    tr = expert.tracker
    hazard = 0.0
    if tr is not None and not tr.finished:
        centre = ego_pose_from_obs(obs, *expert.slot)
        rear = centre_to_rear(*centre, expert.params.rear_axle_offset)
        speed, _, steer, _ = (float(v) for v in obs["agent_pos"])
        swept, times = expert._yield_path(rear, speed, steer, bool(label[2] > 0.5))
        hazard = float(expert.guard.hazard(obs["pedestrians"], centre, swept, times))
    return np.array([hazard, min(clear_before, expert.guard.cfg.clear_steps)], dtype=np.float32)


PROXY_NAMES = (
    "hazard on the plan's swept path",
    "hazard on an arc at the wheel's angle, engaged gear",
    "hazard on an arc at the wheel's angle, either direction",
    "hazard on a straight corridor, either direction",
)
"""The guard's hazard test on the plan's path (what the label follows), then on paths the network can see: the
car's own arc at the current road-wheel angle (a kinematic roll-out over the guard's lookahead) in its engaged
gear or in both directions, and a straight corridor both ways."""


def proxy_hazards(expert: Any, obs: dict[str, Any]) -> np.ndarray:
    """The guard's ``hazard`` on each path of ``PROXY_NAMES`` for this observation -> (4,) float32 (the plan's one
    0 when there is no plan left to drive)."""
    from gym_parking.expert.controller import arc_poses, creep_times
    from gym_parking.expert.expert import ego_pose_from_obs
    from gym_parking.expert.geometry import centre_to_rear

    p = expert.params
    speed, _, steer, gear_f = (float(v) for v in obs["agent_pos"])
    centre = ego_pose_from_obs(obs, *expert.slot)
    rear = centre_to_rear(*centre, p.rear_axle_offset)
    lookahead = expert.config.yielding.lookahead
    guard, peds = expert.guard, obs["pedestrians"]
    times = creep_times(speed, lookahead)

    def hazard(poses: np.ndarray) -> bool:
        return bool(guard.hazard(peds, centre, poses, times))

    out = np.zeros(len(PROXY_NAMES), dtype=np.float32)
    tr = expert.tracker
    if tr is not None and not tr.finished:
        swept, t = expert._swept(rear, speed)
        out[0] = guard.hazard(peds, centre, swept, t)
    k = math.tan(steer) / p.wheelbase
    engaged = -1 if round(gear_f) == 1 else 1
    fwd, back = arc_poses(rear, 1, k, lookahead), arc_poses(rear, -1, k, lookahead)
    out[1] = hazard(fwd if engaged == 1 else back)
    out[2] = hazard(fwd) or hazard(back)
    out[3] = hazard(arc_poses(rear, 1, 0.0, lookahead)) or hazard(arc_poses(rear, -1, 0.0, lookahead))
    return out


def drive(
    driver_path: str | None,
    episodes: int,
    seed: int,
    expert_share: float,
    scenario: str,
    yield_path: str = "plan",
) -> dict[str, Any]:
    """Drive ``episodes`` episodes (seeds ``seed`` onwards) and record, per step, what the network sees, the label,
    the labelling expert's plan and guard features, the label's reason and, on standing steps, the driving
    network's probability of a throttle as its next pedal (NaN elsewhere, and everywhere for the expert alone)
    -> arrays over all steps, and the episodes' terminations."""
    import torch

    torch.set_num_threads(1)
    from parking_dataset.drivers import driver_for
    from parking_dataset.episode import make_env
    from parking_dataset.settings import RecordSettings

    settings = RecordSettings(
        episodes=episodes,
        scenarios=(scenario,),
        seed=seed,
        bev=True,  # the driving network reads the BEV (a camera-free recording needs it anyway)
        cameras=False,
        driver="dagger" if driver_path else "expert",
        dagger_policy=driver_path,
        dagger_expert_share=expert_share,
        start_distance=(6.5, 8.5),
        start_side="ahead",
        expert_yield_path=yield_path,
    )
    env = make_env(scenario, settings)
    driver = driver_for(settings)
    expert = driver.expert if driver_path else driver
    keys = ("state", "goal", "peds", "action", "episode", "plan", "guard", "proxy", "p_go")
    rows: dict[str, list[Any]] = {k: [] for k in keys}
    reasons: list[str] = []
    outcomes: Counter[str] = Counter()
    for i in range(episodes):
        obs, _ = env.reset(seed=seed + i)
        if hasattr(driver, "seed_episode"):
            driver.seed_episode(seed + i)
        driver.reset(env)
        done, info = False, {}
        while not done:
            clear_before = expert.guard.clear_count
            label = driver.act(obs)
            rows["state"].append(np.asarray(obs["agent_pos"], dtype=np.float32))
            rows["goal"].append(np.asarray(obs["goal"], dtype=np.float32))
            rows["peds"].append(np.asarray(obs["pedestrians"], dtype=np.float32))
            rows["action"].append(np.asarray(label, dtype=np.float32))
            rows["episode"].append(i)
            rows["plan"].append(plan_features(expert, obs))
            rows["guard"].append(guard_features(expert, obs, label, clear_before))
            rows["proxy"].append(proxy_hazards(expert, obs))
            reasons.append(expert.last_reason)
            standing = abs(float(obs["agent_pos"][0])) < expert.params.standstill_speed
            rows["p_go"].append(driver.policy_go_probability(obs) if driver_path and standing else math.nan)
            executed = driver.executed_action() if driver_path else label
            obs, _, terminated, truncated, info = env.step(executed)
            done = terminated or truncated
        outcomes[str(info.get("termination"))] += 1
    env.close()
    out: dict[str, Any] = {
        k: np.stack(v) if k not in ("episode", "p_go") else np.asarray(v) for k, v in rows.items()
    }
    out["reason"] = np.asarray(reasons)
    out["outcomes"] = outcomes
    return out


def _drive_chunk(job: tuple[str | None, int, int, float, str, str]) -> dict[str, Any]:
    return drive(*job)


def drive_parallel(
    driver_path: str | None,
    episodes: int,
    seed: int,
    expert_share: float,
    scenario: str,
    workers: int,
    yield_path: str = "plan",
) -> dict[str, Any]:
    """``drive`` split over ``workers`` processes in contiguous seed ranges, joined in seed order (the same
    frames as one process gives)."""
    if workers <= 1:
        return drive(driver_path, episodes, seed, expert_share, scenario, yield_path)
    import multiprocessing as mp

    bounds = np.linspace(0, episodes, workers + 1).astype(int)
    starts = [int(a) for a, b in itertools.pairwise(bounds) if b > a]
    jobs = [
        (driver_path, int(b - a), seed + int(a), expert_share, scenario, yield_path)
        for a, b in itertools.pairwise(bounds)
        if b > a
    ]
    with mp.get_context("spawn").Pool(len(jobs)) as pool:
        parts = pool.map(_drive_chunk, jobs)
    out: dict[str, Any] = {}
    for k in parts[0]:
        if k == "outcomes":
            out[k] = sum((p[k] for p in parts), Counter())
        elif k == "episode":  # episode numbers continue across the chunks
            out[k] = np.concatenate([p[k] + a for p, a in zip(parts, starts, strict=True)])
        else:
            out[k] = np.concatenate([p[k] for p in parts])
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(
        "--driver", default=None, help="a pretrained_model folder that drives (default: the expert)"
    )
    p.add_argument("--expert-share", type=float, default=0.3)
    p.add_argument("--episodes", type=int, default=200)
    p.add_argument("--seed", type=int, default=61000)
    p.add_argument("--scenario", default="perpendicular", choices=("perpendicular", "parallel"))
    p.add_argument("--test-share", type=float, default=0.2)
    p.add_argument("--epochs", type=int, default=60)
    p.add_argument(
        "--yield-path",
        default="plan",
        choices=YIELD_PATHS,
        help="whose path the labelling expert's guard checks (YieldConfig.path; the plan features stay the plan's)",
    )
    p.add_argument("--workers", type=int, default=1, help="processes that drive (one thread each)")
    p.add_argument("--output", type=Path, default=None)
    p.add_argument("--frames-npz", type=Path, default=None, help="also save the standing frames' arrays here")
    args = p.parse_args(argv)

    import torch

    torch.set_num_threads(1)
    t0 = time.time()
    d = drive_parallel(
        args.driver, args.episodes, args.seed, args.expert_share, args.scenario, args.workers, args.yield_path
    )
    drive_s = time.time() - t0
    groups = yield_probe.standing_groups(d["action"], d["state"], d["episode"])
    frames = np.flatnonzero(groups[standing_info_probe.GO_GROUP] | groups[standing_info_probe.HOLD_GROUP])
    if len(frames) == 0:
        raise SystemExit("no standing frames after moving")
    label = groups[standing_info_probe.GO_GROUP][frames]
    test = standing_info_probe.episode_split(d["episode"][frames], args.test_share, 0)
    state, goal, peds = d["state"][frames], d["goal"][frames], d["peds"][frames]
    plan, guard, proxy = d["plan"][frames], d["guard"][frames], d["proxy"][frames]
    reason = d["reason"][frames]
    out: dict[str, Any] = {
        "driver": args.driver or "expert",
        "expert_share": args.expert_share if args.driver else 1.0,
        "yield_path": args.yield_path,
        "episodes": args.episodes,
        "seed": args.seed,
        "scenario": args.scenario,
        "outcomes": dict(d["outcomes"]),
        "frames_driven": int(len(d["episode"])),
        "frames": int(len(frames)),
        "pull_away_share": float(label.mean()),
        "test_frames": int(test.sum()),
        "reasons_pull_away": dict(Counter(reason[label].tolist()).most_common()),
        "reasons_hold": dict(Counter(reason[~label].tolist()).most_common()),
        "hold_with_hazard_now": float(guard[~label, 0].mean()) if (~label).any() else None,
        "pull_away_with_hazard_now": float(guard[label, 0].mean()) if label.any() else None,
        "classifier": [],
        "drive_seconds": round(drive_s, 1),
    }
    print(
        f"{len(d['episode'])} frames driven in {drive_s:.0f} s, {dict(d['outcomes'])}; {len(frames)} standing after "
        f"moving ({label.mean():.1%} pull away), {test.sum()} held out",
        flush=True,
    )
    print(f"reasons, pull away: {out['reasons_pull_away']}; hold: {out['reasons_hold']}", flush=True)
    # Every standing frame after moving, then without the parked end (the plan driven to its end: the expert holds
    # in the slot until the env counts the park), where the guard's waits and the tracker's starts are left.
    subsets = {"all": np.ones(len(frames), bool), "without the parked end": reason != "finished"}
    sets = {n: standing_info_probe.features(state, goal, peds, n) for n in standing_info_probe.FEATURE_SETS}
    walkers_now = sets[standing_info_probe.FEATURE_SETS[1]]
    sets[PLAN_FEATURE_SETS[0]] = np.concatenate([walkers_now, plan], axis=1)
    sets[PLAN_FEATURE_SETS[1]] = np.concatenate([walkers_now, plan, guard], axis=1)

    p_go = d["p_go"][frames]
    for subset, keep in subsets.items():
        tr, te = keep & ~test, keep & test
        if len(np.unique(label[tr])) < 2 or len(np.unique(label[te])) < 2:
            print(f"{subset}: one class only, skipped")
            continue
        for name, x in sets.items():
            s_tr, s_te = standing_info_probe.fit_and_score(x[tr], label[tr], x[te], args.epochs, 0)
            row = {
                "subset": subset,
                "frames": int(keep.sum()),
                "test_frames": int(te.sum()),
                "features": name,
                "train_auc": standing_info_probe.roc_auc(s_tr, label[tr]),
                "test_auc": standing_info_probe.roc_auc(s_te, label[te]),
            }
            out["classifier"].append(row)
            print(
                f"{subset} ({keep.sum()} frames), MLP, {name}: held-out AUC {row['test_auc']:.3f} "
                f"(train {row['train_auc']:.3f})",
                flush=True,
            )
        for j, name in enumerate(PROXY_NAMES):
            # A hazard says hold: its complement scores a pull-away (on the held-out frames, as the rest).
            auc = standing_info_probe.roc_auc(1.0 - proxy[te, j], label[te])
            row = {
                "subset": subset,
                "proxy": name,
                "test_auc": auc,
                "share_of_holds_flagged": float(proxy[keep & ~label, j].mean()),
                "share_of_pull_aways_flagged": float(proxy[keep & label, j].mean()),
            }
            out.setdefault("proxies", []).append(row)
            print(
                f"{subset}: {name}: held-out AUC {auc:.3f}; flags {row['share_of_holds_flagged']:.1%} of holds, "
                f"{row['share_of_pull_aways_flagged']:.1%} of pull-aways",
                flush=True,
            )
        if args.driver:
            row = {"subset": subset, "network_test_auc": standing_info_probe.roc_auc(p_go[te], label[te])}
            out.setdefault("network", []).append(row)
            print(
                f"{subset}: the driving network's own held-out AUC {row['network_test_auc']:.3f}", flush=True
            )
    if args.frames_npz:
        np.savez_compressed(
            args.frames_npz,
            **{
                k: d[k][frames]
                for k in ("state", "goal", "peds", "action", "episode", "plan", "guard", "proxy")
            },
            p_go=d["p_go"][frames],
            reason=reason,
            label=label,
            test=test,
        )
    out["seconds"] = round(time.time() - t0, 1)
    if args.output:
        args.output.write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
