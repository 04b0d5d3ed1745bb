"""The deep ensemble of ParkFormer networks (``ensemble_paths``): members, their inputs and the mixed decoding."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import torch

from gym_parking.features import OBS_STATE
from lerobot_parkformer import ParkformerPolicy, make_parkformer_pre_post_processors
from lerobot_parkformer.testing import observation, synthetic_batch, tiny_config


def _save(folder: Path, seed: int, mean: torch.Tensor, std: torch.Tensor, **overrides) -> Path:
    """A tiny bev_gt checkpoint folder as lerobot-train writes one (weights, config, processors with stats)."""
    torch.manual_seed(seed)
    cfg = tiny_config(**{"perception": "bev_gt", "n_action_steps": 1, **overrides})
    policy = ParkformerPolicy(cfg)
    pre, post = make_parkformer_pre_post_processors(
        cfg, dataset_stats={OBS_STATE: {"mean": mean, "std": std}}
    )
    for obj in (policy, pre, post):
        obj.save_pretrained(folder)
    return folder


UNIT = (torch.zeros(4), torch.ones(4))


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("ensemble")
    return {
        "a": _save(root / "a", 0, *UNIT),
        "b": _save(root / "b", 1, *UNIT),
        "b_other_stats": _save(
            root / "b2", 1, torch.tensor([0.5, -0.2, 0.1, 0.4]), torch.tensor([2.0, 0.5, 3.0, 1.5])
        ),
    }


def _with_members(folder: Path, members: list[Path], tmp_path: Path) -> ParkformerPolicy:
    """``folder``'s checkpoint with ``ensemble_paths`` set in a copy of its config.json, loaded as LeRobot does."""
    copy = tmp_path / f"{folder.name}_ens"
    copy.mkdir(parents=True)
    for f in folder.iterdir():
        (copy / f.name).write_bytes(f.read_bytes())
    cfg = json.loads((copy / "config.json").read_text())
    (copy / "config.json").write_text(json.dumps({**cfg, "ensemble_paths": [str(m) for m in members]}))
    return ParkformerPolicy.from_pretrained(copy).eval()


def test_an_ensemble_of_a_network_with_itself_decodes_as_the_network_alone(checkpoints, tmp_path):
    obs = observation(synthetic_batch(8, seed=5))
    alone = ParkformerPolicy.from_pretrained(checkpoints["a"]).eval()
    twice = _with_members(checkpoints["a"], [checkpoints["a"], checkpoints["a"]], tmp_path)
    assert len(twice._members) == 2
    torch.testing.assert_close(twice.predict_action_chunk(obs), alone.predict_action_chunk(obs))
    alone.reset(), twice.reset()
    torch.testing.assert_close(twice.select_action(obs), alone.select_action(obs))
    # The member is not part of this checkpoint's weights.
    assert set(twice.state_dict()) == set(alone.state_dict())


def test_each_token_is_the_arg_max_of_the_members_mean_distribution(checkpoints):
    a = ParkformerPolicy.from_pretrained(checkpoints["a"]).eval()
    b = ParkformerPolicy.from_pretrained(checkpoints["b"]).eval()
    obs = observation(synthetic_batch(16, seed=6))
    mem_a, mem_b = a.encode(obs)[0], b.encode(obs)[0]
    tok = a.model.tokenizer
    ids = a.model.decoder.generate(mem_a, tok.bos_id, tok.allowed, 3, members=[(b.model.decoder, mem_b)])
    # The first token by hand: the mean of the two networks' first-step distributions.
    bos = torch.full((16, 1), tok.bos_id, dtype=torch.long)
    probs = [
        torch.softmax(m.model.decoder(bos, mem)[:, 0].masked_fill(~tok.allowed[0], -math.inf), dim=-1)
        for m, mem in ((a, mem_a), (b, mem_b))
    ]
    torch.testing.assert_close(ids[:, 0], ((probs[0] + probs[1]) / 2).argmax(dim=-1))
    # The later tokens follow the chosen ones in both decoders: feed the ensemble's own first two tokens back.
    prefix = torch.cat([bos, ids[:, :2]], dim=1)
    later = [
        torch.softmax(m.model.decoder(prefix, mem)[:, 2].masked_fill(~tok.allowed[2], -math.inf), dim=-1)
        for m, mem in ((a, mem_a), (b, mem_b))
    ]
    torch.testing.assert_close(ids[:, 2], ((later[0] + later[1]) / 2).argmax(dim=-1))
    # Not a trivial mixture: on these inputs it differs from network a alone.
    assert not torch.equal(ids, a.model.decoder.generate(mem_a, tok.bos_id, tok.allowed, 3))
    with pytest.raises(ValueError, match="every memory needs 16 rows"):
        a.model.decoder.generate(mem_a, tok.bos_id, tok.allowed, 3, members=[(b.model.decoder, mem_b[:8])])


def test_a_member_reads_the_state_renormalized_by_its_own_statistics(checkpoints, tmp_path):
    ens = _with_members(checkpoints["a"], [checkpoints["b"], checkpoints["b_other_stats"]], tmp_path)
    obs = observation(synthetic_batch(4, seed=7))
    (_, same), (_, other) = ens._members
    assert ens._member_batch(obs, same) is obs  # equal statistics: the batch itself
    renormed = ens._member_batch(obs, other)
    raw = obs[OBS_STATE]  # this policy's statistics are (0, 1): the normalized state is the raw one
    torch.testing.assert_close(renormed[OBS_STATE], (raw - other[0]) / other[1])
    assert (
        renormed[OBS_STATE] is not obs[OBS_STATE] and renormed["observation.goal"] is obs["observation.goal"]
    )
    # The memory each member decodes from is its network's on its own normalization of the state.
    _, _, members = ens._action_memory(obs)
    b_net = ParkformerPolicy.from_pretrained(checkpoints["b_other_stats"]).eval()
    torch.testing.assert_close(members[1][1], b_net.encode(renormed)[0])
    assert not torch.allclose(members[1][1], members[0][1])  # the same weights as member 0, other inputs
    ens._state_stats = None
    with pytest.raises(ValueError, match="ensemble_paths needs this checkpoint's observation.state"):
        ens.predict_action_chunk(obs)


def test_members_that_do_not_fit_are_named(checkpoints, tmp_path):
    with pytest.raises(ValueError, match="is not a checkpoint folder"):
        _with_members(checkpoints["a"], [tmp_path / "nowhere"], tmp_path / "x")
    cams = _save(tmp_path / "cams", 2, *UNIT, perception="cameras")
    with pytest.raises(ValueError, match="other perception"):
        _with_members(checkpoints["a"], [cams], tmp_path / "y")
    bins = _save(tmp_path / "bins", 3, *UNIT, steer_bins=[-1.0, -0.5, 0.0, 0.5, 1.0])
    with pytest.raises(ValueError, match="other action bins"):
        _with_members(checkpoints["a"], [bins], tmp_path / "z")
    with pytest.raises(ValueError, match="ensemble_paths must be non-empty folder paths"):
        tiny_config(ensemble_paths=[""])
