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
