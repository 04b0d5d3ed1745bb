"""Why does the DAgger labeller brake? Counts the expert's label reasons over policy-driven episodes.

Drives ``--episodes`` DAgger episodes the way ``parking-dataset record --dagger`` does (same env, seeds, expert
share and mixing draw; nothing is written) and, for every frame, reads why the labelling expert gave its label
(``ParkingExpert.last_reason``: tracking, segment start or stop, off the deviation limits, a pedestrian yield, a
gear change braked on the move, no plan). It prints the share of frames whose label is a full brake while the car
moves, split by reason, and the same within 1 m of the slot centre, for the labeller as recorded so far and, with
``--replan-moving``, for the labeller that re-plans on the move (``ExpertConfig.replan_while_moving``); also the
full brakes while the car stands, by reason. ``--lane-end-prob``, ``--lane-end-side``, ``--start-distance`` and
``--start-side`` are the recorder's options, so a round recorded with them can be re-driven (session 49's
lane-end round: ``--seed 62000 --lane-end-prob 1.0 --lane-end-side ahead --start-distance 2.5,6``).

    HF_HUB_OFFLINE=1 OMP_NUM_THREADS=1 python bench/label_reasons.py \
        lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --episodes 20 --seed 40000 --replan-moving
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections import Counter
from typing import Any

import numpy as np

from gym_parking.vehicle import VehicleParams

STANDING_SPEED = VehicleParams().standstill_speed


def label_reasons(
    policy: str,
    episodes: int,
    seed: int,
    scenario: str,
    expert_share: float,
    opening_margin: float | None,
    replan_moving: bool,
    lane_end_prob: float = 0.0,
    lane_end_side: str = "any",
    start_distance: tuple[float, float] | None = None,
    start_side: str = "any",
) -> dict[str, Any]:
    """Drive the episodes and count label reasons (see the module docstring)."""
    from lerobot_parkformer.dagger import DaggerDriver
    from parking_dataset.episode import make_env
    from parking_dataset.settings import RecordSettings

    extra: dict[str, Any] = {} if start_distance is None else {"start_distance": tuple(start_distance)}
    settings = RecordSettings(
        episodes=episodes,
        scenarios=(scenario,),
        seed=seed,
        bev=True,
        cameras=False,
        driver="dagger",
        dagger_policy=policy,
        dagger_expert_share=expert_share,
        expert_opening_margin=opening_margin,
        dagger_replan_moving=replan_moving,
        lane_end_prob=lane_end_prob,
        lane_end_side=lane_end_side,
        start_side=start_side,
        **extra,
    )
    env = make_env(scenario, settings)
    driver = DaggerDriver(
        policy, expert_share, expert_opening_margin=opening_margin, replan_while_moving=replan_moving
    )
    frames = 0
    moving_brake: Counter[str] = Counter()
    near_frames = 0
    near_brake: Counter[str] = Counter()
    standing_brake: Counter[str] = Counter()
    outcomes: Counter[str] = Counter()
    replans = []
    t0 = time.perf_counter()
    for i in range(episodes):
        obs, _ = env.reset(seed=seed + i)
        driver.seed_episode(seed + i)
        driver.reset(env)
        done, info = False, {}
        while not done:
            label = driver.act(obs)
            reason = driver.expert.last_reason
            speed = float(obs["agent_pos"][0])
            near = math.hypot(float(obs["goal"][0]), float(obs["goal"][1])) < 1.0
            frames += 1
            near_frames += near
            if label[0] <= -1.0 and abs(speed) >= STANDING_SPEED:
                moving_brake[reason] += 1
                if near:
                    near_brake[reason] += 1
            elif label[0] <= -1.0:
                standing_brake[reason] += 1
            obs, _, terminated, truncated, info = env.step(driver.executed_action())
            done = terminated or truncated
        outcomes[str(info.get("termination"))] += 1
        replans.append(driver.replans)
    env.close()
    return {
        "policy": policy,
        "episodes": episodes,
        "seed": seed,
        "scenario": scenario,
        "expert_share": expert_share,
        "opening_margin": opening_margin,
        "replan_moving": replan_moving,
        "frames": frames,
        "moving_full_brake": sum(moving_brake.values()),
        "moving_full_brake_by_reason": dict(moving_brake.most_common()),
        "frames_within_1m": near_frames,
        "moving_full_brake_within_1m": sum(near_brake.values()),
        "moving_full_brake_within_1m_by_reason": dict(near_brake.most_common()),
        "standing_full_brake": sum(standing_brake.values()),
        "standing_full_brake_by_reason": dict(standing_brake.most_common()),
        "lane_end_prob": lane_end_prob,
        "lane_end_side": lane_end_side,
        "start_distance": None if start_distance is None else list(start_distance),
        "start_side": start_side,
        "terminations": dict(outcomes),
        "replans_median": float(np.median(replans)),
        "replans_max": int(max(replans)),
        "wall_s": time.perf_counter() - t0,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("policy", help="the pretrained_model folder that drives")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=40000)
    parser.add_argument("--scenario", default="parallel", choices=("perpendicular", "parallel"))
    parser.add_argument(
        "--expert-share",
        type=float,
        default=0.3,
        help="share of steps the expert drives (1.0: the expert alone)",
    )
    parser.add_argument(
        "--expert-opening-margin",
        type=float,
        default=0.5,
        help="the labeller's street opening margin, m (0.5: the default's street recipe)",
    )
    parser.add_argument("--replan-moving", action="store_true", help="the labeller re-plans on the move")
    parser.add_argument("--lane-end-prob", type=float, default=0.0, help="as parking-dataset record's option")
    parser.add_argument("--lane-end-side", default="any", choices=("any", "ahead", "behind"))
    parser.add_argument(
        "--start-distance",
        default=None,
        type=lambda v: tuple(float(x) for x in v.split(",")),
        help="LOW,HIGH, as parking-dataset record's option (default: the world's band)",
    )
    parser.add_argument("--start-side", default="any", choices=("any", "ahead", "behind"))
    parser.add_argument("--json", default=None, help="also write the counts here")
    args = parser.parse_args(argv)
    out = label_reasons(
        args.policy,
        args.episodes,
        args.seed,
        args.scenario,
        args.expert_share,
        args.expert_opening_margin,
        args.replan_moving,
        args.lane_end_prob,
        args.lane_end_side,
        args.start_distance,
        args.start_side,
    )
    f, n = out["frames"], out["frames_within_1m"]
    print(
        f"{out['episodes']} {args.scenario} episodes, {f} frames, replan-moving {args.replan_moving}: "
        f"full brake while moving {out['moving_full_brake']} ({100 * out['moving_full_brake'] / f:.1f} %) "
        f"{out['moving_full_brake_by_reason']}"
    )
    print(
        f"  within 1 m of the slot: {n} frames, moving full brakes {out['moving_full_brake_within_1m']} "
        f"({100 * out['moving_full_brake_within_1m'] / max(n, 1):.1f} %) {out['moving_full_brake_within_1m_by_reason']}"
    )
    print(
        f"  full brake while standing {out['standing_full_brake']} ({100 * out['standing_full_brake'] / f:.1f} %) "
        f"{out['standing_full_brake_by_reason']}"
    )
    print(
        f"  terminations {out['terminations']}, re-plans median {out['replans_median']:.0f} max "
        f"{out['replans_max']}, {out['wall_s']:.0f} s"
    )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
