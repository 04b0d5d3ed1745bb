"""Unit tests of the recorder's pieces that need no LeRobot writing: seeds, segments, filter, targets, metadata."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gym_parking.features import DEPTH_MAX_M, PED_FUTURE
from parking_dataset.episode import downsample_depth, pedestrian_future
from parking_dataset.metadata import rig_metadata
from parking_dataset.settings import (
    PAPER_EPISODES,
    RETRY_SEED_STRIDE,
    QualityFilter,
    RecordSettings,
    default_segment_episodes,
    plan_slots,
)
from parking_dataset.shards import ShardStore, plan_segments


def test_default_plan_is_the_papers_dataset() -> None:
    s = RecordSettings()
    slots = plan_slots(s)
    assert len(slots) == PAPER_EPISODES == 272
    assert s.episodes_per_scenario() == {"perpendicular": 136, "parallel": 136}
    assert [sl.index for sl in slots] == list(range(272))
    seeds = [sl.seed(s.seed, 0) for sl in slots]
    assert seeds == list(range(272))  # episode i gets seed base_seed + i
    retries = {sl.seed(s.seed, a) for sl in slots for a in range(1, 5)}
    assert not retries & set(seeds) and len(retries) == 272 * 4  # a replacement seed is never another slot's


def test_odd_split_and_retry_rule() -> None:
    s = RecordSettings(episodes=5, seed=100)
    assert s.episodes_per_scenario() == {"perpendicular": 3, "parallel": 2}
    slot = plan_slots(s)[4]
    assert slot.scenario == "parallel" and slot.seed(s.seed, 2) == 100 + 4 + 2 * RETRY_SEED_STRIDE


def test_segments_cover_slots_in_order() -> None:
    slots = plan_slots(RecordSettings(episodes=11))
    segs = plan_segments(slots, 4)
    assert [len(s.slots) for s in segs] == [4, 4, 3]
    assert [sl.index for s in segs for sl in s.slots] == list(range(11))
    assert default_segment_episodes(272, 2) == 34 and default_segment_episodes(4, 2) == 1


def test_quality_filter_is_the_papers() -> None:
    q = QualityFilter()
    assert q.rejection_reason("success", 0.49, 0.49) is None
    assert q.rejection_reason("success", 0.5, 0.1).startswith("position_error")
    assert q.rejection_reason("success", 0.1, 0.5).startswith("orientation_error")
    assert q.rejection_reason("collision", 0.0, 0.0) == "termination=collision"
    assert q.rejection_reason("timeout", 0.0, 0.0) == "termination=timeout"
    assert QualityFilter(require_success=False).rejection_reason("max_steps", 0.1, 0.1) is None


def test_settings_roundtrip_and_fingerprint() -> None:
    s = RecordSettings(episodes=6, scenarios=("parallel",), image_size=(64, 96), depth=True)
    assert RecordSettings.from_dict(s.to_dict()) == s
    assert s.fingerprint() == RecordSettings.from_dict(s.to_dict()).fingerprint()
    assert s.fingerprint() != RecordSettings(episodes=7, scenarios=("parallel",)).fingerprint()
    with pytest.raises(ValueError, match="Unknown scenario"):
        RecordSettings(scenarios=("diagonal",))
    # The lane-end option is left out of the settings (and so of the fingerprint) at its default, so recordings
    # made before it existed keep their fingerprint; set, it round-trips and changes the fingerprint.
    assert "lane_end_prob" not in s.to_dict()
    lanes = RecordSettings(
        episodes=6, scenarios=("parallel",), image_size=(64, 96), depth=True, lane_end_prob=0.5
    )
    assert RecordSettings.from_dict(lanes.to_dict()) == lanes and lanes.fingerprint() != s.fingerprint()
    with pytest.raises(ValueError, match="lane_end_prob"):
        RecordSettings(lane_end_prob=-0.1)
    # The lane end's side too: left out at "any", round-trips and changes the fingerprint when set.
    assert "lane_end_side" not in lanes.to_dict()
    ahead = RecordSettings(
        episodes=6,
        scenarios=("parallel",),
        image_size=(64, 96),
        depth=True,
        lane_end_prob=0.5,
        lane_end_side="ahead",
    )
    assert RecordSettings.from_dict(ahead.to_dict()) == ahead and ahead.fingerprint() != lanes.fingerprint()
    with pytest.raises(ValueError, match="lane_end_side"):
        RecordSettings(lane_end_prob=0.5, lane_end_side="left")
    with pytest.raises(ValueError, match="lane_end_prob > 0"):
        RecordSettings(lane_end_side="ahead")
    # So are the start options.
    assert "start_distance" not in s.to_dict() and "start_side" not in s.to_dict()
    starts = RecordSettings(episodes=6, start_distance=(6.5, 8.5), start_side="ahead")
    assert RecordSettings.from_dict(starts.to_dict()) == starts
    assert starts.fingerprint() != RecordSettings(episodes=6).fingerprint()
    assert RecordSettings(episodes=6, start_side="behind").fingerprint() != starts.fingerprint()
    with pytest.raises(ValueError, match="start_side"):
        RecordSettings(start_side="left")
    with pytest.raises(ValueError, match="start_distance"):
        RecordSettings(start_distance=(9.0, 8.0))
    # And the expert's opening margin.
    assert "expert_opening_margin" not in s.to_dict()
    wide = RecordSettings(episodes=6, scenarios=("parallel",), expert_opening_margin=0.5)
    assert RecordSettings.from_dict(wide.to_dict()) == wide
    assert wide.fingerprint() != RecordSettings(episodes=6, scenarios=("parallel",)).fingerprint()
    for bad in (0.0, -0.3, math.nan):
        with pytest.raises(ValueError, match="expert_opening_margin"):
            RecordSettings(expert_opening_margin=bad)
    # And the DAgger labeller's re-plans on the move (only with the dagger driver).
    assert "dagger_replan_moving" not in s.to_dict()
    moving = RecordSettings(episodes=6, driver="dagger", dagger_policy="/ckpt", dagger_replan_moving=True)
    assert RecordSettings.from_dict(moving.to_dict()) == moving
    assert (
        moving.fingerprint()
        != RecordSettings(episodes=6, driver="dagger", dagger_policy="/ckpt").fingerprint()
    )
    with pytest.raises(ValueError, match="dagger_replan_moving"):
        RecordSettings(dagger_replan_moving=True)
    # And the pedestrian-traffic option.
    assert not {"min_pedestrians", "pedestrian_start_window_s", "pedestrian_crossing_share"} & set(
        s.to_dict()
    )
    busy = RecordSettings(
        episodes=6, min_pedestrians=3, pedestrian_start_window_s=6.0, pedestrian_crossing_share=0.9
    )
    assert RecordSettings.from_dict(busy.to_dict()) == busy
    assert busy.fingerprint() != RecordSettings(episodes=6).fingerprint()
    assert busy.pedestrian_traffic().min_count == 3
    for bad, name in (
        ({"min_pedestrians": 5}, "min_pedestrians"),
        ({"min_pedestrians": -1}, "min_pedestrians"),
        ({"pedestrian_start_window_s": 0.0}, "pedestrian_start_window_s"),
        ({"pedestrian_crossing_share": 1.5}, "pedestrian_crossing_share"),
    ):
        with pytest.raises(ValueError, match=name):
            RecordSettings(**bad)


def test_cli_parses_the_start_options() -> None:
    from parking_dataset.cli import build_parser

    parser = build_parser()
    args = parser.parse_args(["record", "--start-distance", "6.5,8.5", "--start-side", "ahead"])
    assert args.start_distance == (6.5, 8.5) and args.start_side == "ahead"
    args = parser.parse_args(["record"])
    assert args.start_distance == RecordSettings.start_distance and args.start_side == "any"
    for bad in (["--start-distance", "7"], ["--start-distance", "8,6"], ["--start-side", "left"]):
        with pytest.raises(SystemExit):
            parser.parse_args(["record", *bad])
    assert parser.parse_args(["record"]).expert_opening_margin is None
    assert parser.parse_args(["record", "--expert-opening-margin", "0.5"]).expert_opening_margin == 0.5
    assert not parser.parse_args(["record"]).dagger_replan_moving
    assert parser.parse_args(["record", "--dagger-replan-moving"]).dagger_replan_moving
    busy = parser.parse_args(
        [
            "record",
            "--min-pedestrians",
            "3",
            "--pedestrian-start-window",
            "6",
            "--pedestrian-crossing-share",
            "0.9",
        ]
    )
    assert (busy.min_pedestrians, busy.pedestrian_start_window, busy.pedestrian_crossing_share) == (
        3,
        6.0,
        0.9,
    )


def test_expert_driver_takes_the_opening_margin() -> None:
    from parking_dataset.drivers import make_driver

    plain, wide = make_driver("expert"), make_driver("expert", expert_opening_margin=0.5)
    assert all(pc.opening_margin is None for pc in plain.config.parallel)
    # Each street attempt first with the margin, then as before; the lot is untouched.
    n = len(plain.config.parallel)
    assert [pc.opening_margin for pc in wide.config.parallel] == [0.5] * n + [None] * n
    assert wide.config.parallel[n:] == plain.config.parallel
    assert wide.config.perpendicular == plain.config.perpendicular
    with pytest.raises(ValueError, match="opening margin"):
        make_driver("expert", expert_opening_margin=0.1)  # not above the street planner's own margin
    with pytest.raises(ValueError, match="expert_opening_margin"):
        make_driver("tests.some_module:factory", expert_opening_margin=0.5)
    with pytest.raises(ValueError, match="replan_while_moving"):
        make_driver("expert", replan_while_moving=True)


def test_driver_for_carries_every_driver_setting() -> None:
    from parking_dataset.drivers import driver_for, make_driver

    # The settings' margin reaches the expert (the recorder's workers and bench_recorder build the driver here).
    wide = driver_for(RecordSettings(expert_opening_margin=0.5))
    assert wide.config.parallel[0].opening_margin == 0.5
    assert driver_for(RecordSettings()).config.parallel[0].opening_margin is None
    # The guard's path reaches the expert too; at its default it stays out of the settings (old fingerprints hold).
    assert driver_for(RecordSettings(expert_yield_path="arc")).config.yielding.path == "arc"
    assert driver_for(RecordSettings()).config.yielding.path == "plan"
    assert "expert_yield_path" not in RecordSettings().to_dict()
    arc = RecordSettings(expert_yield_path="arc")
    assert (
        RecordSettings.from_dict(arc.to_dict()) == arc and arc.fingerprint() != RecordSettings().fingerprint()
    )
    with pytest.raises(ValueError, match="expert_yield_path"):
        RecordSettings(expert_yield_path="corridor")
    with pytest.raises(ValueError, match="yield_path"):
        make_driver("tests.some_module:factory", yield_path="arc")
    # The speed limit near obstacles (expert driver only); off, it stays out of the settings.
    assert driver_for(RecordSettings(expert_obstacle_slow=1.0)).config.obstacle_slow_speed == 1.0
    assert driver_for(RecordSettings()).config.obstacle_slow_speed == 0.0
    assert "expert_obstacle_slow" not in RecordSettings().to_dict()
    slow = RecordSettings(expert_obstacle_slow=1.0)
    assert (
        RecordSettings.from_dict(slow.to_dict()) == slow
        and slow.fingerprint() != RecordSettings().fingerprint()
    )
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="expert_obstacle_slow"):
            RecordSettings(expert_obstacle_slow=bad)
    with pytest.raises(ValueError, match="expert_obstacle_slow"):
        RecordSettings(expert_obstacle_slow=1.0, driver="dagger", dagger_policy="/some/checkpoint")
    with pytest.raises(ValueError, match="obstacle_slow"):
        make_driver("tests.some_module:factory", obstacle_slow=1.0)


def test_manifest_refuses_other_settings(tmp_path) -> None:
    store = ShardStore(tmp_path / "ds")
    store.open(RecordSettings(episodes=4), 2, "a/b")
    store.open(RecordSettings(episodes=4), 2, "a/b")  # same settings: resumes
    with pytest.raises(ValueError, match="other settings"):
        store.open(RecordSettings(episodes=5), 2, "a/b")


def test_pedestrian_future_static_walker_moving_ego() -> None:
    # A pedestrian standing at world (5, 2) while the ego drives along x at 1 m per step with yaw 0, then turns.
    steps = 6
    poses = np.array([[float(t), 0.0, 0.1 * t] for t in range(steps + 1)])
    world = np.array([5.0, 2.0])
    xy = np.zeros((steps + 1, 2, 2))
    mask = np.zeros((steps + 1, 2))
    for s, (x, y, yaw) in enumerate(poses):
        c, si = math.cos(yaw), math.sin(yaw)
        d = world - [x, y]
        xy[s, 0] = [c * d[0] + si * d[1], -si * d[0] + c * d[1]]
        mask[s, 0] = 1.0
    fut = pedestrian_future(xy, mask, poses)
    assert fut.shape == (steps, 2, PED_FUTURE, 3)
    for t in range(steps):
        n_valid = steps - t
        # A static walker's future, seen from the ego frame at t, is where it is now.
        np.testing.assert_allclose(
            fut[t, 0, :n_valid, :2], np.broadcast_to(xy[t, 0], (n_valid, 2)), atol=1e-9
        )
        assert np.all(fut[t, 0, :n_valid, 2] == 1) and np.all(fut[t, 0, n_valid:] == 0)
    assert np.all(fut[:, 1] == 0)  # an empty slot stays empty


def test_downsample_depth_keeps_nearest_and_zeroes_far() -> None:
    d = np.full((4, 16, 16), 1000.0, dtype=np.float32)
    d[0, 0, 0] = 3.0
    d[0, 1, 1] = 2.0
    d[1, 8:, 8:] = DEPTH_MAX_M + 1
    out = downsample_depth(d)
    assert out.shape == (4, 2, 2)
    assert out[0, 0, 0] == 2.0 and out[1, 1, 1] == 0.0 and np.all(out[2] == 0)


def test_rig_metadata_has_every_camera() -> None:
    rig = rig_metadata((128, 128))
    assert [c["name"] for c in rig["cameras"]] == ["front", "rear", "left", "right"]
    k = np.array(rig["cameras"][0]["intrinsics"])
    assert k.shape == (3, 3) and k[0, 2] == 64.0
    assert np.array(rig["cameras"][1]["extrinsics"]).shape == (4, 4)


def test_bev_packing_roundtrips() -> None:
    from gym_parking.features import pack_bev, unpack_bev

    rng = np.random.default_rng(0)
    masks = (rng.random((3, 5, 7, 9)) > 0.6).astype(np.uint8)
    packed = pack_bev(masks)
    assert packed.shape == (3, 7, 9) and packed.dtype == np.uint8
    assert np.array_equal(unpack_bev(packed), masks)
    with pytest.raises(ValueError, match="pack_bev"):
        pack_bev(np.zeros((9, 4, 4)))


def test_card_names_the_start_options() -> None:
    from parking_dataset.card import _making_text

    expert = {"attempts": 2, "kept": 2, "kept_rate": 1.0, "success_rate": 1.0, "terminations": {}}
    expert["rejection_reasons"] = {}

    def text(settings: RecordSettings) -> str:
        info = {
            "settings": settings.to_dict(),
            "settings_fingerprint": settings.fingerprint(),
            "expert": expert,
        }
        return _making_text(info)

    assert "start poses" not in text(RecordSettings(episodes=2))
    line = text(RecordSettings(episodes=2, start_distance=(6.5, 8.5), start_side="ahead"))
    assert "start poses: 6.5-8.5 m from the slot centre, the target slot ahead of the car" in line
    assert "the car past the slot" in text(RecordSettings(episodes=2, start_side="behind"))
    # The pedestrian-traffic option is named only when set.
    assert "busier than the world's default" not in text(RecordSettings(episodes=2))
    busy = text(RecordSettings(episodes=2, min_pedestrians=3, pedestrian_start_window_s=8.0))
    assert "pedestrians: 3-4 an episode, setting off within 8 s, 60% crossing" in busy
    # The guard's path likewise.
    assert "pedestrian guard" not in text(RecordSettings(episodes=2))
    assert "pedestrian guard checks the `arc` path" in text(
        RecordSettings(episodes=2, expert_yield_path="arc")
    )
    assert "near an obstacle" not in text(RecordSettings(episodes=2))
    assert "the expert keeps to 1 m/s where its arc comes near an obstacle" in text(
        RecordSettings(episodes=2, expert_obstacle_slow=1.0)
    )
