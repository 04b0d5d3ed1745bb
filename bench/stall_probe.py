"""Why does a ParkFormer checkpoint time out? The stall probe.

Protocol runs with the policy driving alone while the expert labels every step (the DAgger driver, expert share 0,
as ``bench/yield_probe.py closed-loop``). For every run that ends on the 30 s timeout, the last ``--window`` steps
are read: how many of them the car stood still, and on those standing steps what the expert's label said (pull
away forward, pull away in reverse, or hold the brake) against what the policy did. A policy that stalls at a gear
change stands with the brake on where the expert would pull away, usually in the other gear.

    OMP_NUM_THREADS=1 HF_HUB_OFFLINE=1 python bench/stall_probe.py /tmp/pf_c01/checkpoints/last/pretrained_model \\
        --scenario perpendicular --every 8

Prints a small table and writes JSON with ``--output``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from gym_parking.vehicle import VehicleParams

STANDING_SPEED = VehicleParams().standstill_speed
"""|speed| (m/s) below which a step counts as standing still (the vehicle's own standstill speed)."""


GO_PROB_LEVEL = 0.25
"""A pull-away probability the probe counts as "the network hesitated" (greedy decoding still brakes below 0.5)."""


def stall_steps(speed: np.ndarray, expert: np.ndarray, policy: np.ndarray) -> np.ndarray:
    """(T,) bool: standing steps where the expert pulls away (throttle > 0) and the policy holds (throttle <= 0)."""
    standing = np.abs(np.asarray(speed)) < STANDING_SPEED
    return standing & (np.asarray(expert)[:, 0] > 0) & (np.asarray(policy)[:, 0] <= 0)


def stall_summary(
    speed: np.ndarray, expert: np.ndarray, policy: np.ndarray, go_prob: np.ndarray | None = None
) -> dict[str, float]:
    """Counts over the steps of one run's tail.

    speed (T,) m/s, expert (T, 3) and policy (T, 3) controls (throttle_brake, steer, reverse) -> counts of standing
    steps, of standing steps where the expert pulls away (throttle > 0) forward / in reverse or holds, where the
    policy holds (throttle <= 0) and where both the expert pulls away and the policy asks for the other gear.
    With ``go_prob`` (T,) (the policy's probability of a throttle as its next pedal, NaN where not read) also, over
    the standing steps where the expert pulls away and the policy holds: the sum of that probability and how many
    steps have it >= ``GO_PROB_LEVEL``.
    """
    speed = np.asarray(speed, dtype=np.float64)
    expert = np.asarray(expert, dtype=np.float64)
    policy = np.asarray(policy, dtype=np.float64)
    if expert.shape != policy.shape or expert.shape != (len(speed), 3):
        raise ValueError(
            f"speed (T,), expert and policy (T, 3) expected, got {speed.shape}, {expert.shape}, {policy.shape}"
        )
    standing = np.abs(speed) < STANDING_SPEED
    expert_go = standing & (expert[:, 0] > 0)
    expert_reverse = expert[:, 2] > 0.5
    policy_reverse = policy[:, 2] > 0.5
    out: dict[str, float] = {
        "steps": int(len(speed)),
        "standing": int(standing.sum()),
        "expert_go_forward": int((expert_go & ~expert_reverse).sum()),
        "expert_go_reverse": int((expert_go & expert_reverse).sum()),
        "expert_hold": int((standing & (expert[:, 0] <= 0)).sum()),
        "policy_hold": int((standing & (policy[:, 0] <= 0)).sum()),
        "expert_go_policy_hold": int(stall_steps(speed, expert, policy).sum()),
        "expert_go_other_gear": int((expert_go & (expert_reverse != policy_reverse)).sum()),
    }
    if go_prob is not None:
        go_prob = np.asarray(go_prob, dtype=np.float64)
        if go_prob.shape != speed.shape:
            raise ValueError(f"go_prob (T,) expected, got {go_prob.shape} for T = {len(speed)}")
        sel = stall_steps(speed, expert, policy)
        if np.isnan(go_prob[sel]).any():
            raise ValueError("go_prob is NaN on a standing step where the expert pulls away")
        out["go_prob_sum_expert_go_policy_hold"] = float(go_prob[sel].sum())
        out["go_prob_ge_level_expert_go_policy_hold"] = int((go_prob[sel] >= GO_PROB_LEVEL).sum())
    return out


def final_stop_context(
    speed: np.ndarray, label: np.ndarray, guard: np.ndarray, walker_distance: np.ndarray, lookback: int = 20
) -> dict[str, float] | None:
    """How a run's final standstill began: None when the run does not end standing.

    speed (T,) m/s, label (T, 3) the expert's controls, guard (T,) bool the expert's pedestrian guard held,
    walker_distance (T,) m to the nearest present pedestrian (inf: none). The final standstill is the trailing
    stretch of standing steps; its first step is the stop. Returns its length (steps), the walker distance at the
    stop, and over the ``lookback`` steps before the stop the share where the expert's label brakes (pedal < 0) and
    where its pedestrian guard held: a stop the expert would also have made shows the expert braking before it.
    """
    speed = np.asarray(speed, dtype=np.float64)
    label = np.asarray(label, dtype=np.float64)
    guard = np.asarray(guard, dtype=bool)
    walker_distance = np.asarray(walker_distance, dtype=np.float64)
    n = len(speed)
    if label.shape != (n, 3) or guard.shape != (n,) or walker_distance.shape != (n,):
        raise ValueError(
            f"speed, guard, walker_distance (T,) and label (T, 3) expected, got {speed.shape}, {guard.shape}, "
            f"{walker_distance.shape}, {label.shape}"
        )
    if lookback < 1:
        raise ValueError(f"lookback must be >= 1 step, got {lookback}")
    standing = np.abs(speed) < STANDING_SPEED
    if n == 0 or not standing[-1]:
        return None
    moving = np.flatnonzero(~standing)
    stop = int(moving[-1]) + 1 if len(moving) else 0
    before = slice(max(stop - lookback, 0), stop)
    return {
        "stop_step": stop,
        "standing_steps": n - stop,
        "walker_distance_at_stop": float(walker_distance[stop]),
        "expert_brake_share_before": float((label[before, 0] < 0).mean()) if stop > 0 else float("nan"),
        "expert_guard_share_before": float(guard[before].mean()) if stop > 0 else float("nan"),
    }


def counterfactual_variants() -> dict[str, Any]:
    """Changed copies of an env observation for the ``--counterfactuals`` reading (name -> obs -> obs)."""
    from gym_parking.rig import BEV_CLASSES

    ped_channel = BEV_CLASSES.index("pedestrian")
    car_channel = BEV_CLASSES.index("vehicle")

    def no_pedestrians(obs: dict[str, Any]) -> dict[str, Any]:
        out = dict(obs, pedestrians=np.zeros_like(obs["pedestrians"]))
        if "bev" in obs:
            out["bev"] = obs["bev"].copy()
            out["bev"][ped_channel] = 0
        return out

    def no_parked_cars(obs: dict[str, Any]) -> dict[str, Any]:
        out = dict(obs, bev=obs["bev"].copy())
        out["bev"][car_channel] = 0
        return out

    def other_gear(obs: dict[str, Any]) -> dict[str, Any]:
        state = obs["agent_pos"].copy()
        state[3] = 1.0 - state[3]
        return dict(obs, agent_pos=state)

    return {"no pedestrians": no_pedestrians, "no parked cars": no_parked_cars, "other gear": other_gear}


def variant_summary(
    speed: np.ndarray, expert: np.ndarray, policy: np.ndarray, variant_probs: np.ndarray, names: list[str]
) -> dict[str, float]:
    """Over the standing steps where the expert pulls away and the policy holds: per variant the sum of the
    pull-away probability and the count of steps where it reaches 0.5 (greedy decoding would then likely go)."""
    sel = stall_steps(speed, expert, policy)
    vp = np.asarray(variant_probs, dtype=np.float64)
    if vp.shape != (len(sel), len(names)):
        raise ValueError(f"variant_probs (T, {len(names)}) expected, got {vp.shape}")
    out: dict[str, float] = {"steps": int(sel.sum())}
    for j, name in enumerate(names):
        out[f"{name}: go_prob_sum"] = float(vp[sel, j].sum())
        out[f"{name}: go_prob_ge_0.5"] = int((vp[sel, j] >= 0.5).sum())
    return out


def stall_probe(args: argparse.Namespace) -> dict[str, Any]:
    from labelled_rollouts import labelled_runs

    outcomes: dict[str, int] = {}
    stalls = []
    variants = counterfactual_variants() if args.counterfactuals else None
    names = list(variants) if variants else []
    variant_totals: dict[str, float] = {}
    n_runs = 0
    t0 = time.perf_counter()
    runs = labelled_runs(
        args.checkpoint,
        args.scenario,
        args.quick,
        args.every,
        args.offset,
        go_prob=True,
        standing_speed=STANDING_SPEED,
        variants=variants,
    )
    for lr in runs:
        n_runs += 1
        outcomes[lr.termination] = outcomes.get(lr.termination, 0) + 1
        if lr.termination == "timeout":
            w = args.window
            summary = stall_summary(lr.speed[-w:], lr.label[-w:], lr.action[-w:], lr.go_prob[-w:])
            stop = final_stop_context(lr.speed, lr.label, lr.guard, lr.walker_distance)
            stalls.append(
                {"seed": lr.run.seed, "target_slot": lr.run.target_slot, **summary, "final_stop": stop}
            )
            if variants:
                vs = variant_summary(
                    lr.speed[-w:], lr.label[-w:], lr.action[-w:], lr.go_prob_variants[-w:], names
                )
                for k, v in vs.items():
                    variant_totals[k] = variant_totals.get(k, 0) + v
    keys = stall_summary(np.zeros(1), np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(1))
    total = {k: sum(s[k] for s in stalls) for k in keys}
    n_standing = sum(1 for s in stalls if s["standing"] >= 0.8 * s["steps"])
    out = {
        "checkpoint": str(args.checkpoint),
        "scenario": args.scenario,
        "runs": n_runs,
        "outcomes": outcomes,
        "timeouts": len(stalls),
        "timeouts_standing_80pct_of_window": n_standing,
        "window_steps": args.window,
        "totals_over_timeout_windows": total,
        "wall_s": round(time.perf_counter() - t0, 1),
        "stalls": stalls,
    }
    if variants:
        out["counterfactuals_over_expert_go_policy_hold_steps"] = variant_totals
    st = max(total["standing"], 1)
    print(
        f"{args.scenario}: {n_runs} runs {outcomes}; {len(stalls)} timeouts, {n_standing} of them standing for "
        f">= 80 % of the last {args.window} steps. On their {total['standing']} standing steps the expert pulls away "
        f"forward on {100 * total['expert_go_forward'] / st:.1f} %, in reverse on "
        f"{100 * total['expert_go_reverse'] / st:.1f} %, holds on {100 * total['expert_hold'] / st:.1f} %; the "
        f"policy holds on {100 * total['policy_hold'] / st:.1f} % (on {total['expert_go_policy_hold']} steps where "
        f"the expert pulls away), and asks for the other gear than the expert on {total['expert_go_other_gear']} "
        "of the expert's pull-away steps. On those pull-away steps where it holds, its mean probability of a "
        f"throttle is {total['go_prob_sum_expert_go_policy_hold'] / max(total['expert_go_policy_hold'], 1):.3f} "
        f"({total['go_prob_ge_level_expert_go_policy_hold']} steps at >= {GO_PROB_LEVEL})."
    )
    stops = [
        s["final_stop"] for s in stalls if s["final_stop"] is not None and s["final_stop"]["stop_step"] > 0
    ]
    if stops:
        dist = np.array([s["walker_distance_at_stop"] for s in stops])
        brake = np.array([s["expert_brake_share_before"] for s in stops])
        guard = np.array([s["expert_guard_share_before"] for s in stops])
        out["final_stops"] = {
            "timeouts_ending_in_a_stop": len(stops),
            "walker_within_6m_at_stop": int((dist < 6.0).sum()),
            "walker_distance_at_stop_median_m": float(np.median(dist)),
            "expert_braking_before_stop_majority": int((brake >= 0.5).sum()),
            "expert_guard_before_stop_any": int((guard > 0).sum()),
        }
        print(
            f"final stops of {len(stops)} timeouts (after moving): a walker within 6 m at the stop in "
            f"{int((dist < 6.0).sum())} (median nearest walker {np.median(dist):.1f} m); the expert's label brakes "
            f"on most of the 2 s before the stop in {int((brake >= 0.5).sum())}, its pedestrian guard held in that "
            f"time in {int((guard > 0).sum())}."
        )
    if variants:
        n = max(variant_totals.get("steps", 0), 1)
        base = total["go_prob_sum_expert_go_policy_hold"] / max(total["expert_go_policy_hold"], 1)
        print(f"counterfactuals on {variant_totals.get('steps', 0)} such steps (inputs: mean {base:.3f}):")
        for name in names:
            print(
                f"  {name}: mean pull-away probability {variant_totals[f'{name}: go_prob_sum'] / n:.3f}, "
                f">= 0.5 on {100 * variant_totals[f'{name}: go_prob_ge_0.5'] / n:.1f} % of the steps"
            )
    return out


def main(argv: list[str] | None = None) -> None:
    from labelled_rollouts import add_run_arguments

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path)
    add_run_arguments(p)
    p.add_argument("--window", type=int, default=100, help="last steps of a timeout inspected (100 = 10 s)")
    p.add_argument(
        "--counterfactuals",
        action="store_true",
        help="also read the pull-away probability with the pedestrians removed, the parked cars removed and the "
        "gear flipped (standing steps only)",
    )
    p.add_argument("--output", type=Path, help="write the result as JSON here")
    args = p.parse_args(argv)
    result = stall_probe(args)
    if args.output:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
