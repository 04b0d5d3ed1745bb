import json

import pytest
import torch
from safetensors.torch import load_file

from gym_parking.features import OBS_STATE
from lerobot_parkformer import ParkformerPolicy, make_parkformer_pre_post_processors
from lerobot_parkformer.soup import EGO_FIRST_LAYER, NORMALIZER_FILE, make_soup, soup_state_dict
from lerobot_parkformer.testing import observation, synthetic_batch, tiny_config


def _trained(seed: int, **overrides) -> ParkformerPolicy:
    torch.manual_seed(seed)
    policy = ParkformerPolicy(tiny_config(perception="bev_gt", **overrides))
    batch = synthetic_batch(4, bins=policy.config.action_bins)
    opt = torch.optim.Adam(policy.parameters(), lr=1e-3)
    policy.train()
    for _ in range(3):  # move the weights and the BatchNorm statistics off their init
        loss, _ = policy.forward(batch)
        opt.zero_grad()
        loss.backward()
        opt.step()
    policy.eval()
    return policy


def _stats(mean: float, std: float) -> tuple[torch.Tensor, torch.Tensor]:
    return torch.tensor([mean, -mean, 2 * mean, 0.5]), torch.tensor([std, 2 * std, 0.5 * std, 1.5])


def _normalized(obs: dict, stats: tuple[torch.Tensor, torch.Tensor]) -> dict:
    return {**obs, OBS_STATE: (obs[OBS_STATE] - stats[0]) / stats[1]}


def test_a_one_member_soup_reads_the_raw_state_exactly_under_other_statistics():
    policy = _trained(0)
    member_stats, reference_stats = _stats(0.3, 1.2), _stats(-0.1, 0.7)
    soup = soup_state_dict(
        [policy.state_dict()], [member_stats], reference_stats, policy.config.ego_state_indices
    )
    raw = observation(synthetic_batch(3, seed=5))
    expected = policy.model.motion.ego_mlp(_normalized(raw, member_stats)[OBS_STATE])
    policy.load_state_dict(soup)
    got = policy.model.motion.ego_mlp(_normalized(raw, reference_stats)[OBS_STATE])
    torch.testing.assert_close(got, expected, rtol=1e-5, atol=1e-5)
    # Everything but the ego MLP's first layer is copied unchanged.
    for k, v in soup.items():
        if not k.startswith(EGO_FIRST_LAYER):
            torch.testing.assert_close(v, policy.state_dict()[k], rtol=0, atol=0)


def test_the_soup_is_the_weighted_mean_of_its_members():
    a, b = _trained(0), _trained(1)
    stats = _stats(0.0, 1.0)
    idx = a.config.ego_state_indices
    even = soup_state_dict([a.state_dict(), b.state_dict()], [stats, stats], stats, idx)
    skew = soup_state_dict([a.state_dict(), b.state_dict()], [stats, stats], stats, idx, weights=[3, 1])
    for k, va in a.state_dict().items():
        vb = b.state_dict()[k]
        if not va.is_floating_point():
            assert torch.equal(even[k], va)
            continue
        torch.testing.assert_close(even[k], (va + vb) / 2, rtol=1e-6, atol=1e-6)
        torch.testing.assert_close(skew[k], 0.75 * va + 0.25 * vb, rtol=1e-6, atol=1e-6)
    assert not torch.equal(even[f"{EGO_FIRST_LAYER}.weight"], a.state_dict()[f"{EGO_FIRST_LAYER}.weight"])
    with pytest.raises(ValueError, match="soup weights"):
        soup_state_dict([a.state_dict(), b.state_dict()], [stats, stats], stats, idx, weights=[1, -1])
    with pytest.raises(ValueError, match="at least one member"):
        soup_state_dict([], [], stats, idx)


def _save(policy: ParkformerPolicy, path, stats: tuple[torch.Tensor, torch.Tensor]):
    policy.save_pretrained(path)
    pre, post = make_parkformer_pre_post_processors(
        policy.config, dataset_stats={OBS_STATE: {"mean": stats[0], "std": stats[1]}}
    )
    pre.save_pretrained(path)
    post.save_pretrained(path)
    return path


def test_make_soup_writes_a_loadable_checkpoint_and_refuses_mismatches(tmp_path):
    a, b = _trained(0), _trained(1)
    sa, sb = _stats(0.2, 1.1), _stats(-0.3, 0.8)
    pa, pb = _save(a, tmp_path / "a", sa), _save(b, tmp_path / "b", sb)
    assert (pa / NORMALIZER_FILE).is_file()
    out = make_soup([pa, pa], tmp_path / "self_soup")
    # Two copies of one member: the member itself, actions and all.
    soup = ParkformerPolicy.from_pretrained(out)
    obs = _normalized(observation(synthetic_batch(2, seed=3)), sa)
    torch.testing.assert_close(soup.predict_action_chunk(obs), a.predict_action_chunk(obs), rtol=0, atol=0)
    out = make_soup([pa, pb], tmp_path / "soup")
    record = json.loads((out / "SOUP.json").read_text())
    assert len(record["members"]) == 2 and record["reference_member"].endswith("a")
    # The soup keeps the reference member's normalizer statistics.
    kept = load_file(str(out / NORMALIZER_FILE))
    torch.testing.assert_close(kept["observation.state.mean"], sa[0])
    ParkformerPolicy.from_pretrained(out).predict_action_chunk(obs)
    with pytest.raises(FileExistsError, match="not empty"):
        make_soup([pa, pb], tmp_path / "soup")
    other = _save(_trained(2, d_model=48), tmp_path / "wide", sa)
    with pytest.raises(ValueError, match="d_model"):
        make_soup([pa, other], tmp_path / "bad")
    with pytest.raises(FileNotFoundError, match="no model.safetensors"):
        make_soup([pa, tmp_path / "nowhere"], tmp_path / "bad2")
