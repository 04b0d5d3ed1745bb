"""bench/label_reasons.py: the DAgger labeller's reasons for its brake labels, on short real episodes."""

import importlib.util
import json
import os
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from lerobot_parkformer.pretrained import embedded_checkpoint  # noqa: E402

_SPEC = importlib.util.spec_from_file_location(
    "label_reasons", Path(__file__).resolve().parents[1] / "bench" / "label_reasons.py"
)
label_reasons = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(label_reasons)


def test_the_expert_driving_alone_never_brakes_for_a_shift_or_a_deviation(tmp_path: Path, capsys) -> None:
    out_path = tmp_path / "reasons.json"
    rc = label_reasons.main(
        [str(embedded_checkpoint()), "--episodes", "1", "--seed", "40000", "--expert-share", "1.0"]
        + ["--json", str(out_path)]
    )
    assert rc == 0
    out = json.loads(out_path.read_text())
    assert out["frames"] > 0 and sum(out["terminations"].values()) == 1
    by_reason = out["moving_full_brake_by_reason"]
    assert sum(by_reason.values()) == out["moving_full_brake"] > 0  # it stops at its cusps
    assert set(by_reason) <= {"stop", "yield", "track"}, by_reason
    assert out["moving_full_brake_within_1m"] <= out["moving_full_brake"]
    assert "full brake while moving" in capsys.readouterr().out


def test_the_recorders_start_and_lane_end_options_reach_the_env_and_standing_brakes_are_counted(
    tmp_path: Path, monkeypatch
) -> None:
    import parking_dataset.episode as episode

    seen = []
    make_env = episode.make_env

    def spy(scenario, settings):
        seen.append(settings)
        return make_env(scenario, settings)

    monkeypatch.setattr(episode, "make_env", spy)
    out_path = tmp_path / "reasons.json"
    args = ["--episodes", "1", "--seed", "62000", "--expert-share", "1.0", "--json", str(out_path)]
    lane = ["--lane-end-prob", "1.0", "--lane-end-side", "ahead", "--start-distance", "2.5,3.0"]
    assert label_reasons.main([str(embedded_checkpoint()), *args, *lane]) == 0
    (settings,) = seen
    assert (settings.lane_end_prob, settings.lane_end_side) == (1.0, "ahead")
    assert tuple(settings.start_distance) == (2.5, 3.0) and settings.start_side == "any"
    out = json.loads(out_path.read_text())
    assert out["start_distance"] == [2.5, 3.0] and out["terminations"] == {"success": 1}
    standing = out["standing_full_brake_by_reason"]
    assert sum(standing.values()) == out["standing_full_brake"] > 0
    assert "finished" in standing  # the expert stands braked in the slot at the end
