"""The closed-loop benchmark: metric code on hand-made episodes, Wilson intervals, the strict footprint overlap,
the protocol's run list (stable seeds), the expert row, and a policy row through our runner and lerobot-eval."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from gym_parking.layout import split_slots
from gym_parking.vehicle import VehicleParams
from lerobot_parkformer.benchmark import metrics as M
from lerobot_parkformer.benchmark import protocol as P

CAR = VehicleParams()


# ------------------------------------------------------------------------------------------- hand-made episodes
def _rec(
    termination, pe=0.0, oe=0.0, lon=0.0, lat=0.0, t=10.0, slot=1, final=None, collided=(), lat_ms=(1.0,)
):
    slot_pose = (10.0, 2.75, math.pi / 2)
    if final is None:  # place the car at (lon, lat, oe) in the slot frame
        c, s = math.cos(slot_pose[2]), math.sin(slot_pose[2])
        final = (
            slot_pose[0] + lon * c - lat * s,
            slot_pose[1] + lon * s + lat * c,
            slot_pose[2] + math.radians(oe),
        )
    return M.RunRecord(
        scenario="perpendicular",
        target_slot=slot,
        start_pose_index=0,
        repetition=0,
        seed=1,
        termination=termination,
        position_error=pe,
        orientation_error=oe,
        longitudinal_error=lon,
        lateral_error=lat,
        elapsed_time=t,
        steps=int(t * 10),
        final_pose=final,
        slot_pose=slot_pose,
        collided_with=list(collided),
        latency_ms=list(lat_ms),
    )


@pytest.fixture
def episodes() -> list[M.RunRecord]:
    return [
        # a success, centred in the slot, 1 deg off (overlap 98.7 %)
        _rec("success", pe=0.2, oe=1.0, lon=0.0, lat=0.0, t=12.0, slot=1, lat_ms=(2.0, 4.0)),
        # a success with known errors: 0.4 m along the slot and 3 deg -> overlap 88.7 %, not a strict success
        _rec("success", pe=0.4, oe=3.0, lon=0.4, lat=0.0, t=18.0, slot=3, lat_ms=(6.0,)),
        # a collision in the slot (scraped the neighbour while reversing in)
        _rec("collision", pe=0.5, oe=4.0, lon=0.5, lat=0.1, t=9.0, slot=1, collided=["vehicle"]),
        # a collision that ends the run before the car reaches the slot (pedestrian on the aisle)
        _rec("collision", pe=8.0, oe=90.0, lon=6.0, lat=5.3, t=3.0, slot=3, collided=["pedestrian"]),
        # a timeout
        _rec("timeout", pe=1.5, oe=20.0, lon=1.5, lat=0.2, t=30.0, slot=1),
    ]


def test_summary_of_hand_made_episodes(episodes) -> None:
    s = M.summarize(episodes, batch_size=4)
    assert s["n_runs"] == 5
    assert (s["SR"]["k"], s["SR"]["pct"]) == (2, 40.0)
    assert (s["CR"]["k"], s["CR"]["pct"]) == (2, 40.0)
    assert (s["TR"]["k"], s["TR"]["pct"]) == (1, 20.0)
    assert s["other_failure"]["k"] == 0
    # PE, OE, APT: means over the successes only; the collisions' and the timeout's errors do not enter.
    assert s["PE_m"]["mean"] == pytest.approx(0.3)
    assert s["OE_deg"]["mean"] == pytest.approx(2.0)
    assert s["APT_s"]["mean"] == pytest.approx(15.0)
    assert s["PE_m"]["n"] == 2
    assert s["abs_longitudinal_m"]["mean"] == pytest.approx(0.2)
    # Strict: only the centred success has >= 95 % overlap.
    assert s["strict_SR"]["k"] == 1
    assert episodes[0].overlap > 0.95 > episodes[1].overlap
    # Wilson interval of 2/5.
    lo, hi = M.wilson_interval(2, 5)
    assert s["SR"]["ci95"] == pytest.approx([100 * lo, 100 * hi])
    # Latency: median over all calls of all runs (2, 4, 6, 1, 1, 1 ms).
    assert s["latency_ms"]["median"] == pytest.approx(1.5) and s["latency_ms"]["batch_size"] == 4
    assert s["per_slot"] == {
        "1": {"k": 1, "n": 3, "pct": pytest.approx(100 / 3)},
        "3": {"k": 1, "n": 2, "pct": 50.0},
    }
    assert s["collided_with"] == {"pedestrian": 1, "vehicle": 1}
    assert s["terminations"] == {"collision": 2, "success": 2, "timeout": 1}


def test_no_success_gives_empty_means() -> None:
    s = M.summarize([_rec("collision", pe=8.0), _rec("timeout", pe=2.0)])
    assert s["SR"]["pct"] == 0.0 and s["PE_m"]["mean"] is None and s["OE_deg"]["mean"] is None
    md = M.markdown_table(_table({"x": s}))
    assert "| x | 0.00 [0.0, 65.8] | - | - |" in md


def test_record_round_trip(episodes) -> None:
    d = episodes[1].to_dict()
    assert d["success"] and not d["collision"] and d["latency_ms"] == 6.0
    back = M.RunRecord.from_dict(json.loads(json.dumps(d)))
    assert back.termination == "success" and back.final_pose == episodes[1].final_pose


# ------------------------------------------------------------------------------------------- Wilson
@pytest.mark.parametrize(
    ("k", "n", "lo", "hi"),
    [
        # Newcombe (1998), Statistics in Medicine 17:857, Table I (Wilson score interval without correction).
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
        (29, 29, 0.8830, 1.0),
        (5, 10, 0.2366, 0.7634),
    ],
)
def test_wilson_known_values(k, n, lo, hi) -> None:
    a, b = M.wilson_interval(k, n)
    assert a == pytest.approx(lo, abs=6e-5) and b == pytest.approx(hi, abs=6e-5)


def test_wilson_closed_forms() -> None:
    z2 = M.Z95**2
    assert M.wilson_interval(0, 384)[1] == pytest.approx(z2 / (384 + z2))
    assert M.wilson_interval(384, 384)[0] == pytest.approx(384 / (384 + z2))
    assert all(math.isnan(x) for x in M.wilson_interval(0, 0))
    with pytest.raises(ValueError):
        M.wilson_interval(5, 4)


# ------------------------------------------------------------------------------------------- strict overlap
def test_footprint_overlap_hand_made_poses() -> None:
    slot = (5.0, 2.0, math.pi / 2)
    assert M.footprint_overlap(slot, slot) == pytest.approx(1.0)
    # A half turn maps the rectangle onto itself: reverse-in and nose-in parking score the same.
    assert M.footprint_overlap((5.0, 2.0, -math.pi / 2), slot) == pytest.approx(1.0)
    # Shift along the slot by d: overlap 1 - d / length. Across by d: 1 - d / width.
    assert M.footprint_overlap((5.0, 2.2, math.pi / 2), slot) == pytest.approx(1 - 0.2 / CAR.length)
    assert M.footprint_overlap((5.1, 2.0, math.pi / 2), slot) == pytest.approx(1 - 0.1 / CAR.width)
    # 95 % limits: about 0.23 m along or 0.09 m across (HOPE quotes 0.23 m / 0.10 m for its car).
    assert M.footprint_overlap((5.0, 2.0 + 0.23, math.pi / 2), slot) > 0.95
    assert M.footprint_overlap((5.0 + 0.1, 2.0, math.pi / 2), slot) < 0.95
    # Rotation about the centre by 4 deg stays above 95 %, 6 deg does not.
    assert M.footprint_overlap((5.0, 2.0, math.pi / 2 + math.radians(4)), slot) > 0.95
    assert M.footprint_overlap((5.0, 2.0, math.pi / 2 + math.radians(6)), slot) < 0.95
    assert M.footprint_overlap((50.0, 2.0, 0.0), slot) == 0.0


# ------------------------------------------------------------------------------------------- protocol
DIGESTS = {
    ("perpendicular", False): "a142fb150496dd64919abc356f77b2feb939808e4b2a96e0cb74d1f8ed967d18",
    ("perpendicular", True): "27cb064ae798170f0781a886e90bdfd552a3af7355cf47006666acfae05757e0",
    ("parallel", False): "ab6c618d626a073ef403bccce0074d10f0c17b05b72d00c87aa21aac8e2a7b18",
    ("parallel", True): "a803ce61e3363f52cfcd3776dcbc4ba4167c539c771d108fe938361389ff5f6c",
}


@pytest.mark.parametrize(("scenario", "quick"), sorted(DIGESTS))
def test_protocol_run_list_is_stable(scenario, quick) -> None:
    runs = P.make_runs(scenario, quick)
    assert len(runs) == (P.QUICK_RUNS if quick else P.FULL_RUNS)
    # If this fails, the run list (slots, start poses, seeds) changed: results are no longer comparable.
    assert P.runs_digest(runs) == DIGESTS[(scenario, quick)]
    assert P.runs_digest(P.make_runs(scenario, quick)) == DIGESTS[(scenario, quick)]


def test_protocol_structure() -> None:
    perp = P.make_runs("perpendicular")
    assert P.perpendicular_slots() == [1, 5, 9, 13, 19, 23, 27, 31, 33, 37, 41, 45, 51, 55, 59, 63]
    assert set(P.perpendicular_slots()) <= set(split_slots(64, "eval"))
    assert len({r.seed for r in perp}) == 384
    par = P.make_runs("parallel")
    assert sorted({r.target_slot for r in par}) == [1, 3, 5]
    assert len({r.seed for r in par}) == 384 and not {r.seed for r in par} & {r.seed for r in perp}
    assert len(P.make_runs("parallel", parallel_which="all")) == 384
    for r in perp + par:
        assert (
            r.seed == P.SEED_BASE[r.scenario] + 1000 * r.target_slot + 10 * r.start_pose_index + r.repetition
        )
    # Repetitions change only the seed.
    by_key = {}
    for r in perp + par:
        by_key.setdefault((r.scenario, r.target_slot, r.start_pose_index), set()).add(r.start_pose)
    assert all(len(v) == 1 for v in by_key.values())
    # Quick is a subset of full with both perpendicular headings.
    quick = P.make_runs("perpendicular", quick=True)
    assert set(quick) <= set(perp) and {r.start_pose[2] for r in quick} == {0.0, math.pi}


@pytest.mark.parametrize("scenario", P.SCENARIOS)
def test_start_poses_in_the_worlds_band(scenario) -> None:
    for r in P.make_runs(scenario, parallel_which="all"):
        scene = P._static_scene(scenario, r.target_slot)
        t = scene.target
        d = math.hypot(r.start_pose[0] - t.x, r.start_pose[1] - t.y)
        assert 4.0 <= d <= 10.0, (r, d)
        x_min, x_max, yc, _ = min(scene.aisle_axes, key=lambda a: abs(a[2] - t.y))
        margin = CAR.length / 2 + 1.0
        assert x_min + margin - 1e-6 <= r.start_pose[0] <= x_max - margin + 1e-6 and r.start_pose[1] == yc


# ------------------------------------------------------------------------------------------- writers and plots
def _table(rows: dict) -> dict:
    runs = P.make_runs("perpendicular", quick=True)
    proto = P.describe("perpendicular", quick=True)
    return {
        "meta": {
            "command": "cmd",
            "git_commit": M.git_commit(),
            "machine": M.machine_info(),
            "date": "today",
        },
        "scenarios": {
            "perpendicular": {
                "protocol": proto | {"seeds": [r.seed for r in runs]},
                "rows": {
                    k: {"metrics": v, "checkpoint": None, "training_budget": "none"} for k, v in rows.items()
                },
            }
        },
    }


def test_markdown_and_json_writers(tmp_path: Path, episodes) -> None:
    table = _table({"hand": M.summarize(episodes)})
    M.write_json(table, tmp_path / "t.json")
    M.write_markdown(table, tmp_path / "t.md")
    md = (tmp_path / "t.md").read_text()
    assert "| hand | 40.00 [" in md and "git commit" in md and "1001000" in md
    assert (
        json.loads((tmp_path / "t.json").read_text())["scenarios"]["perpendicular"]["protocol"]["n_runs"]
        == 48
    )
    commit = M.git_commit()
    assert commit == "unknown" or len(commit.split("+")[0]) == 40
    assert M.git_commit(tmp_path) == "unknown"


def test_training_curve_parser_and_plots(tmp_path: Path) -> None:
    from lerobot_parkformer.benchmark import viz

    log = tmp_path / "train.log"
    log.write_text(
        "INFO 2025 ot_train.py:351 step:200 smpl:2K ep:7 epch:0.20 loss:2.514 grdn:9.1 lr:1.0e-04 updt_s:0.5\n"
        "INFO 2025 ot_train.py:351 step:400 smpl:3K ep:14 epch:0.40 loss:1.250 grdn:5.0 lr:1.0e-04 updt_s:0.5\n"
    )
    steps, losses = viz.training_curve(tmp_path)
    assert steps == [200.0, 400.0] and losses == [2.514, 1.25]
    assert (
        Path(viz.line_plot({"a": (steps, losses)}, "t", tmp_path / "c.png", "step", "loss")).stat().st_size
        > 0
    )
    assert Path(viz.bar_plot(["1", "3"], {"a": [50.0, 100.0]}, "t", tmp_path / "b.png")).stat().st_size > 0


# ------------------------------------------------------------------------------------------- expert row
def test_expert_row_through_the_cli(tmp_path: Path) -> None:
    from lerobot_parkformer.benchmark.cli import main

    out = tmp_path / "bench"
    rc = main(
        ["--rows", "expert", "--quick", "--limit", "3", "--videos", "1", "--workers", "1",
         "--scenarios", "perpendicular", "parallel", "--output-dir", str(out)]
    )  # fmt: skip
    assert rc == 0
    table = json.loads((out / "table.json").read_text())
    for scenario in P.SCENARIOS:
        row = table["scenarios"][scenario]["rows"]["expert"]
        runs = P.make_runs(scenario, quick=True)[:3]
        assert [r["seed"] for r in row["runs"]] == [r.seed for r in runs]
        assert [r["target_slot"] for r in row["runs"]] == [r.target_slot for r in runs]
        for r in row["runs"]:
            assert r["termination"] in ("success", "collision", "timeout", "out_of_map")
            assert r["start_pose"] == list(runs[row["runs"].index(r)].start_pose)
        assert row["metrics"]["n_runs"] == 3
        assert (out / f"per_slot_success_{scenario}.png").exists()
        assert Path(row["videos"][0]).stat().st_size > 10_000
    assert "| expert |" in (out / "table.md").read_text()


def test_expert_runs_are_deterministic(tmp_path: Path) -> None:
    """Same run, same result; also with the cameras and the video on (the expert row runs without cameras)."""
    from lerobot_parkformer.benchmark.runner import run_expert

    runs = P.make_runs("parallel", quick=True)[5:7]
    a = [r.to_dict() for r in run_expert(runs)]
    b = [r.to_dict() for r in run_expert(runs, video_runs={0: str(tmp_path / "v.mp4")})]
    for x, y in zip(a, b, strict=True):
        for key in ("termination", "position_error", "orientation_error", "final_pose", "steps"):
            assert x[key] == y[key]


# ------------------------------------------------------------------------------------------- policy row
@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory) -> Path:
    """A randomly initialised, tiny ParkFormer saved as a LeRobot checkpoint (weights, config, processors)."""
    import torch
    from lerobot.configs import FeatureType
    from lerobot.envs.utils import env_to_policy_features

    import lerobot_policy_parkformer  # noqa: F401
    from lerobot_parkformer import ParkformerConfig, ParkformerPolicy, make_parkformer_pre_post_processors
    from lerobot_parkformer.env_config import ParkingEnvConfig

    d = tmp_path_factory.mktemp("ckpt") / "pretrained_model"
    feats = env_to_policy_features(ParkingEnvConfig(task="Perpendicular-v0", image_size=64))
    cfg = ParkformerConfig(
        device="cpu",
        input_features={k: v for k, v in feats.items() if v.type is not FeatureType.ACTION},
        output_features={k: v for k, v in feats.items() if v.type is FeatureType.ACTION},
        d_model=32,
        dim_feedforward=64,
        n_heads=2,
        bev_channels=[16, 32],
        lift_channels=8,
        n_encoder_layers=1,
        n_decoder_layers=1,
        depth_bins=8,
    )
    torch.manual_seed(0)
    policy = ParkformerPolicy(cfg)
    pre, post = make_parkformer_pre_post_processors(
        cfg, dataset_stats={"observation.state": {"mean": torch.zeros(4), "std": torch.ones(4)}}
    )
    for obj in (policy, pre, post):
        obj.save_pretrained(d)
    return d


def test_policy_row_batched_runner_with_video(tiny_checkpoint: Path, tmp_path: Path) -> None:
    from lerobot_parkformer.benchmark.runner import load_policy, run_policy

    lp = load_policy(tiny_checkpoint, "perpendicular", device="cpu", episode_length=6)
    assert lp.env_cfg.image_size == 64  # read from the checkpoint's input features
    runs = P.make_runs("perpendicular", quick=True)[:3]
    video = tmp_path / "pf.mp4"
    recs = run_policy(lp, runs, batch_size=2, video_runs={0: str(video)})
    assert [r.seed for r in recs] == [r.seed for r in runs]
    assert [r.target_slot for r in recs] == [r.target_slot for r in runs]
    assert all(
        r.steps <= 6 and r.termination in ("timeout", "collision", "out_of_map", "success") for r in recs
    )
    assert all(len(r.latency_ms) == r.steps for r in recs)
    assert video.stat().st_size > 10_000
    import av

    with av.open(str(video)) as c:
        frame = next(c.decode(video=0)).to_ndarray(format="rgb24")
    # top view + camera tiles + the BEV/attention panel
    assert frame.shape[1] == 3 * frame.shape[0]


def _checkpoint_with(checkpoint: Path, folder: Path, **settings: Any) -> Path:
    """A copy of ``checkpoint`` in ``folder`` with ``settings`` written into its config.json."""
    import shutil

    shutil.copytree(checkpoint, folder)
    cfg = json.loads((folder / "config.json").read_text())
    cfg.update(settings)
    (folder / "config.json").write_text(json.dumps(cfg))
    return folder


def test_rows_with_a_guard_rule_a_hand_made_input_or_another_decoding_are_labelled(
    tiny_checkpoint: Path, tmp_path: Path, episodes
) -> None:
    from lerobot_parkformer.benchmark.runner import decoding_of, guard_rule_of, hand_made_inputs_of

    # The network alone, with the paper's inputs and greedy decoding.
    assert guard_rule_of(tiny_checkpoint) is None and hand_made_inputs_of(tiny_checkpoint) is None
    assert decoding_of(tiny_checkpoint) is None
    guarded = _checkpoint_with(
        tiny_checkpoint,
        tmp_path / "guarded",
        pedestrian_guard="arc_resume",
        pedestrian_guard_unstall_steps=10,
    )
    shorter = _checkpoint_with(
        tiny_checkpoint, tmp_path / "shorter", pedestrian_guard="arc", pedestrian_guard_lookahead_m=2.0
    )
    assert guard_rule_of(shorter) == "pedestrian_guard='arc', lookahead_m=2.0"
    fed = _checkpoint_with(tiny_checkpoint, tmp_path / "fed", arc_hazard_input=True, arc_hazard_lr_scale=30.0)
    rule, inputs = guard_rule_of(guarded), hand_made_inputs_of(fed)
    assert rule == "pedestrian_guard='arc_resume', unstall_steps=10"
    assert inputs == "arc_hazard_input=True, arc_hazard_lr_scale=30.0"
    assert guard_rule_of(fed) is None and hand_made_inputs_of(guarded) is None
    mirrored = _checkpoint_with(
        tiny_checkpoint, tmp_path / "mirrored", mirror_ensemble=True, decoding="pedal_mass"
    )
    how = decoding_of(mirrored)
    assert how == "decoding='pedal_mass', mirror_ensemble=True on perpendicular"
    both = _checkpoint_with(
        tiny_checkpoint,
        tmp_path / "both",
        mirror_ensemble=True,
        mirror_ensemble_scenarios=["perpendicular", "parallel"],
    )
    assert decoding_of(both) == "mirror_ensemble=True on perpendicular+parallel"
    coasting = _checkpoint_with(tiny_checkpoint, tmp_path / "coasting", pedal_mean_moving=True)
    assert decoding_of(coasting) == "pedal_mean_moving=True"
    shrinking = _checkpoint_with(
        tiny_checkpoint, tmp_path / "shrinking", pedal_mean_moving=True, pedal_mean_throttle_only=True
    )
    assert decoding_of(shrinking) == "pedal_mean_moving=True, pedal_mean_throttle_only=True"
    leading = _checkpoint_with(tiny_checkpoint, tmp_path / "leading", steer_lead_steps=1)
    assert decoding_of(leading) == "steer_lead_steps=1"
    assert decoding_of(guarded) is None and guard_rule_of(mirrored) is None
    # The obstacle brake is a rule too, with or without the pedestrian guard; steer_mean names its variants.
    braked = _checkpoint_with(
        tiny_checkpoint,
        tmp_path / "braked",
        perception="bev_gt",
        obstacle_brake=True,
        obstacle_brake_margin_m=0.2,
    )
    assert guard_rule_of(braked) == (
        "obstacle_brake=True, brake_margin_m=0.2, brake_reaction_s=0.1, brake_extra_m=0.1"
    )
    aware = _checkpoint_with(
        tiny_checkpoint,
        tmp_path / "aware",
        perception="bev_gt",
        obstacle_brake=True,
        obstacle_brake_pedal_aware=True,
    )
    assert guard_rule_of(aware).endswith("brake_extra_m=0.1, brake_pedal_aware=True")
    slowed = _checkpoint_with(
        tiny_checkpoint,
        tmp_path / "slowed",
        perception="bev_gt",
        obstacle_slow_speed=1.0,
        obstacle_slow_goal_radius_m=1.5,
    )
    assert guard_rule_of(slowed) == (
        "obstacle_slow_speed=1.0, slow_lookahead_m=2.0, slow_margin_m=0.3, slow_goal_radius_m=1.5"
    )
    held = _checkpoint_with(tiny_checkpoint, tmp_path / "held", park_hold=True, park_hold_yaw_deg=1.0)
    assert guard_rule_of(held) == "park_hold=True, hold_radius_m=0.3, hold_yaw_deg=1.0, hold_speed=0.5"
    late = _checkpoint_with(tiny_checkpoint, tmp_path / "late", park_hold=True, park_hold_late_steps=200)
    assert guard_rule_of(late) == (
        "park_hold=True, hold_radius_m=0.3, hold_yaw_deg=0.5, hold_speed=0.5, hold_late_steps=200, "
        "hold_late_yaw_deg=1.5"
    )
    meaned = _checkpoint_with(
        tiny_checkpoint, tmp_path / "meaned", decoding="steer_mean", steer_mean_in_forward=False
    )
    assert decoding_of(meaned) == "decoding='steer_mean', steer_mean_in_forward=False"
    assert guard_rule_of(meaned) is None
    # A deep ensemble names its members (the label only reads config.json: no member is loaded here).
    ens = _checkpoint_with(tiny_checkpoint, tmp_path / "ens", ensemble_paths=["/ckpt/b", "/ckpt/c"])
    assert decoding_of(ens) == "ensemble_paths=['/ckpt/b', '/ckpt/c']"
    table = _table({name: M.summarize(episodes) for name in ("pf", "pf_guard", "pf_hz", "pf_me")})
    rows = table["scenarios"]["perpendicular"]["rows"]
    rows["pf_guard"]["test_time_rule"] = rule
    rows["pf_hz"]["hand_made_inputs"] = inputs
    rows["pf_me"]["decoding"] = how
    md = M.markdown_table(table)
    decoding_line = md.split("Rows decoded otherwise")[1].split("\n")[0]
    assert decoding_line.endswith(f"network alone (`docs/policy.md`): pf_me: `{how}`.")
    rule_line = md.split("Rows with a test-time rule")[1].split("\n")[0]
    assert f"not the paper's end-to-end policy; `docs/policy.md`): pf_guard: `{rule}`." in rule_line
    assert "pf:" not in rule_line and "pf_hz" not in rule_line
    input_line = md.split("Rows whose network has a hand-made input")[1].split("\n")[0]
    assert input_line.endswith(f"the paper does not have (`docs/policy.md`): pf_hz: `{inputs}`.")
    # A table of plain rows says nothing of rules or inputs.
    plain = M.markdown_table(_table({"pf": M.summarize(episodes)}))
    assert (
        "test-time rule" not in plain and "hand-made input" not in plain and "decoded otherwise" not in plain
    )


def test_a_sampling_policy_row_repeats_bit_for_bit(tiny_checkpoint: Path, tmp_path: Path) -> None:
    """decoding="sample": the runner seeds torch per batch and the videos' extra forward passes draw from a forked
    RNG, so the same runs give the same poses, filmed or not; and sampling does drive differently from greedy."""
    import json
    import shutil

    from lerobot_parkformer.benchmark.runner import load_policy, run_policy

    sampled = tmp_path / "sampled"
    shutil.copytree(tiny_checkpoint, sampled)
    cfg = json.loads((sampled / "config.json").read_text())
    (sampled / "config.json").write_text(json.dumps({**cfg, "decoding": "sample", "temperature": 5.0}))
    runs = P.make_runs("perpendicular", quick=True)[:3]

    def poses(path: Path, video_runs: dict | None = None) -> list:
        lp = load_policy(path, "perpendicular", device="cpu", episode_length=8)
        return [r.final_pose for r in run_policy(lp, runs, batch_size=2, video_runs=video_runs)]

    first = poses(sampled)
    assert poses(sampled, {1: str(tmp_path / "v.mp4")}) == first
    assert poses(tiny_checkpoint) != first


def test_sample_standing_reads_the_state_statistics_of_the_saved_preprocessor(
    tiny_checkpoint: Path, tmp_path: Path
) -> None:
    import json
    import shutil

    import torch

    from lerobot_parkformer import ParkformerPolicy

    assert ParkformerPolicy.from_pretrained(tiny_checkpoint)._state_stats is None  # greedy needs none
    ckpt = tmp_path / "standing"
    shutil.copytree(tiny_checkpoint, ckpt)
    cfg = json.loads((ckpt / "config.json").read_text())
    (ckpt / "config.json").write_text(json.dumps({**cfg, "decoding": "sample_standing"}))
    mean, std = ParkformerPolicy.from_pretrained(ckpt)._state_stats
    torch.testing.assert_close(mean, torch.zeros(4))  # the fixture's normalizer statistics
    torch.testing.assert_close(std, torch.ones(4))
    # So does a steer mean that keeps a standing car's steer greedy; the whole-distribution mean reads no speed.
    steer = {**cfg, "decoding": "steer_mean"}
    (ckpt / "config.json").write_text(json.dumps(steer))
    assert ParkformerPolicy.from_pretrained(ckpt)._state_stats is None
    for split in ("steer_mean_when_standing", "steer_mean_in_forward"):  # each reads a raw state entry
        (ckpt / "config.json").write_text(json.dumps({**steer, split: False}))
        torch.testing.assert_close(ParkformerPolicy.from_pretrained(ckpt)._state_stats[1], torch.ones(4))
    # The park hold alone reads the raw speed too (until session 50 it was not listed, and lerobot-eval with
    # --policy.park_hold=true alone stopped on the missing statistics).
    (ckpt / "config.json").write_text(json.dumps({**cfg, "park_hold": True}))
    torch.testing.assert_close(ParkformerPolicy.from_pretrained(ckpt)._state_stats[1], torch.ones(4))
    (ckpt / "policy_preprocessor.json").unlink()
    with pytest.raises(ValueError, match="policy_preprocessor.json"):
        ParkformerPolicy.from_pretrained(ckpt)


def test_lerobot_eval_cli_on_a_checkpoint(tiny_checkpoint: Path, tmp_path: Path) -> None:
    from lerobot_parkformer.benchmark.runner import run_lerobot_eval

    out = run_lerobot_eval(
        tiny_checkpoint, "parallel", tmp_path / "le", n_episodes=1, batch_size=1,
        extra_args=["--env.episode_length=4"], timeout=300,
    )  # fmt: skip
    assert "--env.image_size=64" in out["command"]
    assert out["n_episodes"] == 1 and len(out["successes"]) == 1
    assert out["video_paths"] and Path(out["video_paths"][0]).exists()


def test_env_config_for_a_policy_that_does_not_name_its_bev_grid(tmp_path) -> None:
    # ACT trained on a dataset with the raster: only the input feature's shape says the grid.
    from gym_parking.features import BEV_GT_SPEC
    from lerobot_parkformer.benchmark.runner import env_config_for

    feats = {
        "observation.images.front": {"type": "VISUAL", "shape": [3, 96, 96]},
        "observation.bev": {"type": "STATE", "shape": [32, 32]},
    }
    (tmp_path / "config.json").write_text(json.dumps({"type": "act", "input_features": feats}))
    cfg = env_config_for(tmp_path, "parallel")
    assert cfg.bev and cfg.image_size == 96
    assert cfg.features["bev"].shape[-2:] == (32, 32)
    feats["observation.bev"]["shape"] = list(BEV_GT_SPEC.shape)
    (tmp_path / "config.json").write_text(json.dumps({"type": "act", "input_features": feats}))
    assert env_config_for(tmp_path, "parallel").features["bev"].shape[-2:] == BEV_GT_SPEC.shape


def test_select_rows_keeps_the_filmed_rows_only() -> None:
    import torch

    from lerobot_parkformer.benchmark.runner import _select_rows

    obs = {"observation.state": torch.arange(12.0).reshape(4, 3), "task": ["a", "b", "c", "d"], "scalar": 1.0}
    out = _select_rows(obs, [1, 3])
    assert out["observation.state"].tolist() == [[3.0, 4.0, 5.0], [9.0, 10.0, 11.0]]
    assert out["task"] == ["b", "d"] and out["scalar"] == 1.0


def test_lerobot_env_config_defaults_to_the_recorded_bev_grid() -> None:
    from gym_parking.features import BEV_GT_SPEC
    from lerobot_parkformer.env_config import ParkingEnvConfig

    cfg = ParkingEnvConfig(bev=True)
    assert cfg.features["bev"].shape[-2:] == BEV_GT_SPEC.shape


def test_training_budget_names_the_run_and_the_network_a_fine_tune_continued(tmp_path: Path) -> None:
    from lerobot_parkformer.benchmark.runner import training_budget_of

    def checkpoint(folder: Path, **policy: Any) -> Path:
        folder.mkdir(parents=True)
        cfg = {"steps": 3000, "batch_size": 64, "dataset": {"repo_id": "u/data"}, "policy": policy}
        (folder / "train_config.json").write_text(json.dumps(cfg))
        return folder

    scratch = checkpoint(tmp_path / "a" / "checkpoints" / "001500" / "pretrained_model")
    assert training_budget_of(scratch) == "1500 steps x batch 64 on u/data"  # the step folder, not --steps
    stage = checkpoint(tmp_path / "b" / "last", pretrained_path=str(scratch))
    assert training_budget_of(stage) == f"3000 steps x batch 64 on u/data; fine-tuned from {scratch}"
    assert training_budget_of(tmp_path / "none") is None
