"""``python -m lerobot_parkformer.benchmark``: the closed-loop benchmark table (see docs/benchmark.md).

Examples::

    # the expert on the quick protocol (48 runs a scenario)
    python -m lerobot_parkformer.benchmark --rows expert --quick --output-dir outputs/benchmark_quick
    # full protocol (384 runs a scenario), expert + learned rows
    python -m lerobot_parkformer.benchmark --rows expert \
        --policy parkformer=outputs/train/parkformer/checkpoints/last/pretrained_model \
        --policy act=outputs/train/act/checkpoints/last/pretrained_model --output-dir outputs/benchmark

Rows evaluated earlier in the same ``--output-dir`` are kept (same protocol digest only) unless ``--fresh``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from . import metrics as M
from . import protocol as P
from . import runner as R


def _kv(items: list[str] | None, what: str) -> dict[str, str]:
    out = {}
    for it in items or []:
        if "=" not in it:
            raise SystemExit(f"--{what} expects NAME=VALUE, got {it!r}")
        k, v = it.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m lerobot_parkformer.benchmark",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--rows", nargs="*", default=[], help="built-in rows: 'expert'")
    p.add_argument(
        "--policy", action="append", metavar="NAME=CKPT", help="a learned row: LeRobot checkpoint dir"
    )
    p.add_argument("--budget", action="append", metavar="NAME=TEXT", help="training budget text of a row")
    p.add_argument(
        "--train-dir", action="append", metavar="NAME=DIR", help="lerobot-train output dir (curves)"
    )
    p.add_argument("--scenarios", nargs="+", default=list(P.SCENARIOS), choices=P.SCENARIOS)
    p.add_argument(
        "--quick", action="store_true", help=f"{P.QUICK_RUNS} runs a scenario instead of {P.FULL_RUNS}"
    )
    p.add_argument("--parallel-slots", default="eval", choices=("eval", "all"))
    p.add_argument(
        "--limit", type=int, default=None, help="only the first N runs of each scenario (smoke tests)"
    )
    p.add_argument("--output-dir", default="outputs/benchmark")
    p.add_argument("--fresh", action="store_true", help="discard rows stored in an existing table.json")
    p.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1), help="expert processes")
    p.add_argument("--batch-size", type=int, default=8, help="envs per policy inference batch")
    p.add_argument("--device", default=None, help="policy device (default: the checkpoint's)")
    p.add_argument("--videos", type=int, default=2, help="videos per row and scenario")
    p.add_argument(
        "--env-arg",
        action="append",
        metavar="KEY=JSON",
        help="override a ParkingEnvConfig field for policy rows (e.g. episode_length=20 for a smoke test; "
        "anything but the defaults leaves the protocol and is written into the table)",
    )
    p.add_argument("--expert-kwargs", default="{}", help="JSON kwargs of ParkingExpert")
    p.add_argument(
        "--lerobot-eval-check",
        type=int,
        default=0,
        metavar="N",
        help="also run the real lerobot-eval with N episodes per learned row and scenario (cross-check)",
    )
    return p


def _video_indices(n: int, k: int) -> list[int]:
    if k <= 0 or n == 0:
        return []
    return sorted({int(round(x)) for x in np.linspace(0, n - 1, min(k, n))})


def _progress(row: str, scenario: str):
    t0 = time.time()

    def cb(i: int, n: int, r: M.RunRecord) -> None:
        print(
            f"[{row} {scenario} {i}/{n} {time.time() - t0:6.0f}s] slot {r.target_slot:2d} pose {r.start_pose_index:2d} "
            f"rep {r.repetition} seed {r.seed}: {r.termination:<10} PE {r.position_error:5.2f} m "
            f"OE {r.orientation_error:5.1f} deg t {r.elapsed_time:4.1f} s",
            flush=True,
        )

    return cb


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    policies = _kv(args.policy, "policy")
    budgets = _kv(args.budget, "budget")
    train_dirs = _kv(args.train_dir, "train-dir")
    env_args = {k: json.loads(v) for k, v in _kv(args.env_arg, "env-arg").items()}
    rows: list[R.RowSpec] = []
    for name in args.rows:
        if name != "expert":
            raise SystemExit(f"unknown built-in row {name!r}; learned rows are given with --policy NAME=CKPT")
        rows.append(
            R.RowSpec(
                "expert",
                "expert",
                None,
                budgets.get("expert", "scripted (no training)"),
                json.loads(args.expert_kwargs),
            )
        )
    for name, path in policies.items():
        if not (Path(path) / "config.json").exists():
            raise SystemExit(f"--policy {name}={path}: no config.json there (want a pretrained_model dir)")
        rows.append(R.RowSpec(name, "policy", path, budgets.get(name) or R.training_budget_of(path)))
    if not rows:
        raise SystemExit("nothing to evaluate: give --rows expert and/or --policy NAME=CKPT")

    out = Path(args.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    table_path = out / "table.json"
    table: dict = {"meta": {}, "scenarios": {}}
    if table_path.exists() and not args.fresh:
        table = json.loads(table_path.read_text())
    commands = table.get("meta", {}).get("commands", [])
    table["meta"] = {
        "command": "python -m lerobot_parkformer.benchmark "
        + shlex.join(argv if argv is not None else sys.argv[1:]),
        "commands": commands
        + [
            "python -m lerobot_parkformer.benchmark " + shlex.join(argv if argv is not None else sys.argv[1:])
        ],
        "git_commit": M.git_commit(),
        "code_digest": M.code_digest(),
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "machine": M.machine_info(),
        "protocol_note": (
            ("QUICK " if args.quick else "")
            + "E2E-Parking-style: perpendicular 16 held-out slots x 6 start poses x 4 repetitions; parallel "
            + (
                "3 held-out slots x 16 start poses x 8 repetitions"
                if args.parallel_slots == "eval"
                else "all 6 slots x 16 start poses x 4 repetitions"
            )
            + (f"; LIMITED to the first {args.limit} runs" if args.limit else "")
            + "; seeds = base + 1000 slot + 10 pose + repetition (docs/benchmark.md)"
            + (f"; ENV OVERRIDES for policy rows {env_args}" if env_args else "")
        ),
    }

    for scenario in args.scenarios:
        runs = P.make_runs(scenario, quick=args.quick, parallel_which=args.parallel_slots)
        if args.limit:
            runs = runs[: args.limit]
        proto = P.describe(scenario, args.quick, args.parallel_slots)
        proto["digest"] = P.runs_digest(runs)
        proto["n_runs"] = len(runs)
        proto["seeds"] = [r.seed for r in runs]
        proto["slots"] = sorted({r.target_slot for r in runs})
        proto["n_start_poses"] = len({r.start_pose_index for r in runs})
        proto["n_repetitions"] = len({r.repetition for r in runs})
        print(f"== {scenario}: {len(runs)} runs, protocol digest {proto['digest'][:16]}")
        print(f"   slots {proto['slots']}; seeds: {' '.join(str(s) for s in proto['seeds'])}", flush=True)
        sc = table["scenarios"].get(scenario)
        if sc is None or sc["protocol"]["digest"] != proto["digest"]:
            if sc is not None:
                print(f"   (stored rows for {scenario} used another protocol; dropped)")
            sc = {"protocol": proto, "rows": {}}
        sc["protocol"] = proto
        table["scenarios"][scenario] = sc
        vids = _video_indices(len(runs), args.videos)
        for row in rows:
            video_runs = {i: str(out / "videos" / f"{row.name}_{scenario}_{i:03d}.mp4") for i in vids}
            t0 = time.time()
            code_before = M.code_digest()
            if row.kind == "expert":
                recs = R.run_expert(
                    runs,
                    args.workers,
                    expert_kwargs=row.expert_kwargs,
                    video_runs=video_runs,
                    progress=_progress(row.name, scenario),
                )
                batch = None
            else:
                lp = R.load_policy(row.policy_path, scenario, device=args.device, **env_args)
                recs = R.run_policy(
                    lp, runs, args.batch_size, video_runs=video_runs, progress=_progress(row.name, scenario)
                )
                batch = min(args.batch_size, len(runs))
            wall = time.time() - t0
            summary = M.summarize(recs, batch_size=batch)
            entry = {
                "kind": row.kind,
                "checkpoint": row.policy_path,
                "training_budget": row.training_budget,
                "test_time_rule": R.guard_rule_of(row.policy_path) if row.kind == "policy" else None,
                "hand_made_inputs": R.hand_made_inputs_of(row.policy_path) if row.kind == "policy" else None,
                "decoding": R.decoding_of(row.policy_path) if row.kind == "policy" else None,
                "wall_time_s": wall,
                "metrics": summary,
                "videos": [video_runs[i] for i in vids],
                "runs": [r.to_dict() for r in recs],
                "provenance": {
                    **{k: table["meta"][k] for k in ("command", "git_commit", "date", "machine")},
                    "code_digest": code_before,
                },
            }
            code_after = M.code_digest()
            if code_after["sha256"] != code_before["sha256"]:
                # Another checkout edit landed while the row ran: the row mixes code versions. Say so.
                entry["provenance"]["code_digest_after"] = code_after
                print(
                    f"   WARNING: source files changed while {row.name} {scenario} ran (code digest differs)"
                )
            if row.kind == "policy" and args.lerobot_eval_check > 0:
                chk = R.run_lerobot_eval(
                    row.policy_path,
                    scenario,
                    out / "lerobot_eval" / f"{row.name}_{scenario}",
                    n_episodes=args.lerobot_eval_check,
                    batch_size=min(args.batch_size, args.lerobot_eval_check),
                    device=args.device or "cpu",
                    extra_args=[
                        f"--env.{k}={str(v).lower() if isinstance(v, bool) else v}"
                        for k, v in env_args.items()
                    ],
                )
                chk.pop("eval_info", None)
                entry["lerobot_eval_check"] = chk
                print(
                    f"   lerobot-eval cross-check: pc_success {chk['pc_success']:.1f} over {chk['n_episodes']} episodes"
                )
            sc["rows"][row.name] = entry
            s = summary
            print(
                f"-> {row.name} {scenario}: SR {s['SR']['pct']:.2f}% {s['SR']['ci95']} | strict SR {s['strict_SR']['pct']:.2f}% "
                f"| CR {s['CR']['pct']:.2f}% | TR {s['TR']['pct']:.2f}% | PE {s['PE_m']['mean']} m | "
                f"OE {s['OE_deg']['mean']} deg | APT {s['APT_s']['mean']} s | latency {s['latency_ms']['median']} ms "
                f"| {wall:.0f} s wall",
                flush=True,
            )
            M.write_json(table, table_path)  # keep partial results

    write_outputs(table, out, train_dirs)
    print(f"wrote {out / 'table.md'} and {table_path}")
    return 0


def write_outputs(table: dict, out: Path, train_dirs: dict[str, str] | None = None) -> None:
    from .viz import bar_plot, line_plot, training_curve

    M.write_json(table, out / "table.json")
    M.write_markdown(table, out / "table.md")
    for scenario, sc in table["scenarios"].items():
        rows = list(sc["rows"])
        slots = sorted({int(k) for r in rows for k in sc["rows"][r]["metrics"]["per_slot"]})
        series = {
            r: [sc["rows"][r]["metrics"]["per_slot"].get(str(s), {}).get("pct", float("nan")) for s in slots]
            for r in rows
        }
        bar_plot(
            [str(s) for s in slots],
            series,
            f"per-slot success, {scenario}",
            out / f"per_slot_success_{scenario}.png",
        )
    if train_dirs:
        curves = {name: training_curve(d) for name, d in train_dirs.items()}
        line_plot(curves, "training loss (lerobot-train log)", out / "training_curves.png", "step", "loss")


if __name__ == "__main__":
    raise SystemExit(main())
