"""The mirror image of a policy batch and the mirror ensemble (``mirror_ensemble``)."""

import pytest
import torch

from gym_parking.action_bins import ActionBins
from gym_parking.env import TASK_DESCRIPTIONS
from gym_parking.features import (
    CAMERA_KEYS,
    OBS_BEV,
    OBS_DEPTH,
    OBS_GOAL,
    OBS_PEDESTRIANS,
    OBS_PEDESTRIANS_FUTURE,
    OBS_STATE,
)
from lerobot_parkformer import ParkformerPolicy
from lerobot_parkformer.mirror import mirror_batch, mirror_token_permutation, paired_batch
from lerobot_parkformer.testing import observation, synthetic_batch, tiny_config
from lerobot_parkformer.tokenizer import ControlTokenizer


def test_mirror_batch_negates_the_lateral_quantities_and_is_its_own_inverse():
    batch = synthetic_batch(3)
    mean, std = torch.tensor([0.1, -0.2, 0.05, 0.4]), torch.tensor([1.5, 0.7, 0.2, 0.5])
    m = mirror_batch(batch, mean, std)
    raw = batch[OBS_STATE] * std + mean
    raw_m = m[OBS_STATE] * std + mean
    torch.testing.assert_close(raw_m[:, 2], -raw[:, 2])  # the wheel angle, in raw units
    torch.testing.assert_close(m[OBS_STATE][:, [0, 1, 3]], batch[OBS_STATE][:, [0, 1, 3]])
    torch.testing.assert_close(m[OBS_GOAL], batch[OBS_GOAL] * torch.tensor([1.0, -1.0, -1.0]))
    sign = torch.tensor([1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0])
    torch.testing.assert_close(m[OBS_PEDESTRIANS], batch[OBS_PEDESTRIANS] * sign)
    torch.testing.assert_close(
        m[OBS_PEDESTRIANS_FUTURE], batch[OBS_PEDESTRIANS_FUTURE] * torch.tensor([1.0, -1, 1])
    )
    torch.testing.assert_close(m[OBS_BEV][..., 0], batch[OBS_BEV][..., -1])  # ego y columns reversed
    front, rear, left, right = CAMERA_KEYS
    torch.testing.assert_close(m[left], batch[right].flip(-1))
    torch.testing.assert_close(m[front], batch[front].flip(-1))
    torch.testing.assert_close(m[OBS_DEPTH][:, 2], batch[OBS_DEPTH][:, 3].flip(-1))
    torch.testing.assert_close(m["action"], batch["action"])  # other keys are copied
    twice = mirror_batch(m, mean, std)
    for key, value in batch.items():
        torch.testing.assert_close(twice[key], value, msg=key)
    # Absent pedestrian rows stay all zero (not -0.0), and the input is not changed in place.
    assert not torch.signbit(m[OBS_PEDESTRIANS][batch[OBS_PEDESTRIANS] == 0]).any()
    assert not torch.equal(m[OBS_GOAL], batch[OBS_GOAL])


def test_paired_batch_stacks_tensors_and_joins_lists():
    a = {"x": torch.zeros(2, 3), "task": ["p", "q"], "n": 7}
    b = {"x": torch.ones(2, 3), "task": ["p'", "q'"], "n": 7}
    out = paired_batch(a, b)
    assert out["x"].shape == (4, 3) and out["x"][2:].eq(1).all()
    assert out["task"] == ["p", "q", "p'", "q'"] and out["n"] == 7


def test_mirror_token_permutation_reverses_the_steer_bins_only():
    tok = ControlTokenizer(ActionBins(), n_steps=2)
    perm = mirror_token_permutation(tok)
    torch.testing.assert_close(perm[perm], torch.arange(tok.vocab_size))  # an involution
    lo, hi = tok.id_range(1)
    steer = tok.axis_values(1)
    torch.testing.assert_close(steer[perm[lo:hi] - lo], -steer)
    outside = torch.cat([torch.arange(0, lo), torch.arange(hi, tok.vocab_size)])
    torch.testing.assert_close(perm[outside], outside)
    lopsided = ControlTokenizer(ActionBins(steer=(-1.0, -0.5, 0.0, 1.0)), n_steps=1)
    with pytest.raises(ValueError, match="steer bins symmetric"):
        mirror_token_permutation(lopsided)


def _policy(mirror: bool, perception: str, **overrides) -> ParkformerPolicy:
    torch.manual_seed(0)
    cfg = tiny_config(perception=perception, n_action_steps=1, mirror_ensemble=mirror, **overrides)
    policy = ParkformerPolicy(cfg)
    policy._state_stats = (torch.zeros(4), torch.ones(4))  # normalized state = raw state
    return policy.eval()


@pytest.mark.parametrize("perception", ["bev_gt", "cameras"])
def test_mirror_ensemble_steers_the_mirror_image_exactly_the_other_way(perception):
    obs = observation(synthetic_batch(6, seed=3))
    obs["task"] = [TASK_DESCRIPTIONS["perpendicular"]] * 6
    mirrored = mirror_batch(obs, torch.zeros(4), torch.ones(4))
    flip = torch.tensor([1.0, -1.0, 1.0])
    ensemble = _policy(True, perception)
    ensemble.reset()
    a = ensemble.select_action(obs)
    ensemble.reset()
    b = ensemble.select_action(mirrored)
    torch.testing.assert_close(b, a * flip)
    chunk = ensemble.predict_action_chunk(obs)
    torch.testing.assert_close(ensemble.predict_action_chunk(mirrored), chunk * flip)
    assert chunk.shape == (6, ensemble.config.n_future_steps, 3)
    # The same network decoded alone has a handedness: the test above can fail.
    plain = _policy(False, perception)
    plain.load_state_dict(ensemble.state_dict())
    plain.reset()
    a = plain.predict_action_chunk(obs)
    assert not torch.allclose(plain.predict_action_chunk(mirrored), a * flip)


def test_mirror_ensemble_decodes_the_other_scenarios_samples_as_the_network_alone():
    obs = observation(synthetic_batch(6, seed=4))
    lot, street = TASK_DESCRIPTIONS["perpendicular"], TASK_DESCRIPTIONS["parallel"]
    obs["task"] = [lot, street, street, lot, street, lot]
    is_street = torch.tensor([t == street for t in obs["task"]])
    ensemble, plain = _policy(True, "bev_gt"), _policy(False, "bev_gt")
    plain.load_state_dict(ensemble.state_dict())
    got, alone = ensemble.predict_action_chunk(obs), plain.predict_action_chunk(obs)
    torch.testing.assert_close(got[is_street], alone[is_street])
    assert not torch.allclose(got[~is_street], alone[~is_street])
    # The lot rows stay exactly equivariant.
    mirrored = mirror_batch(obs, torch.zeros(4), torch.ones(4))
    flip = torch.tensor([1.0, -1.0, 1.0])
    torch.testing.assert_close(ensemble.predict_action_chunk(mirrored)[~is_street], got[~is_street] * flip)
    # With both scenarios chosen no task is needed; with one it is, and the error says so.
    both = _policy(True, "bev_gt", mirror_ensemble_scenarios=["perpendicular", "parallel"])
    untasked = {k: v for k, v in obs.items() if k != "task"}
    assert both.predict_action_chunk(untasked).shape == got.shape
    with pytest.raises(ValueError, match="mirror_ensemble needs the batch's 'task' strings"):
        ensemble.predict_action_chunk(untasked)
    with pytest.raises(ValueError, match="mirror_ensemble_scenarios must be a non-empty subset"):
        tiny_config(mirror_ensemble_scenarios=[])


def test_mirror_ensemble_refuses_a_policy_without_state_statistics():
    policy = _policy(True, "bev_gt")
    policy._state_stats = None
    with pytest.raises(ValueError, match="mirror_ensemble needs the dataset's observation.state"):
        policy.select_action(observation(synthetic_batch(1)))


def _augment_pair(prob: float, scenarios: list[str]) -> tuple[ParkformerPolicy, ParkformerPolicy]:
    torch.manual_seed(0)
    # No teacher forcing: its draws would come after the augmentation's and differ between the two policies.
    fixed = dict(perception="bev_gt", ped_teacher_forcing=0.0)
    aug = ParkformerPolicy(tiny_config(**fixed, mirror_augment_prob=prob, mirror_augment_scenarios=scenarios))
    plain = ParkformerPolicy(tiny_config(**fixed))
    plain.load_state_dict(aug.state_dict())
    for p in (aug, plain):
        p._state_stats = (torch.tensor([0.2, 0.0, 0.1, 0.5]), torch.tensor([1.0, 2.0, 0.3, 0.5]))
        p.train()
    return aug, plain


def test_mirror_augment_trains_on_the_mirror_image_of_the_chosen_scenarios_samples():
    batch = synthetic_batch(4, seed=5)
    batch["task"] = [TASK_DESCRIPTIONS["perpendicular"]] * 4
    aug, plain = _augment_pair(1.0, ["perpendicular"])
    loss_aug, info = aug.forward(batch)
    assert info["mirrored"] == 1.0
    mirrored = mirror_batch(batch, *plain._state_stats)
    mirrored["action"] = batch["action"] * torch.tensor([1.0, -1.0, 1.0])
    loss_mirrored, _ = plain.forward(mirrored)
    loss_plain, _ = plain.forward(batch)
    torch.testing.assert_close(loss_aug, loss_mirrored)
    assert not torch.allclose(loss_aug, loss_plain)
    # Street samples are left as they are; so is everything outside training.
    street = dict(batch, task=[TASK_DESCRIPTIONS["parallel"]] * 4)
    loss_street, info = aug.forward(street)
    assert info["mirrored"] == 0.0
    torch.testing.assert_close(loss_street, plain.forward(street)[0])
    aug.load_state_dict(plain.state_dict())  # the same batch-norm statistics
    aug.eval()
    plain.eval()
    torch.testing.assert_close(aug.forward(batch)[0], plain.forward(batch)[0])


def test_mirror_augment_names_what_it_is_missing():
    aug, _ = _augment_pair(0.5, ["perpendicular"])
    batch = synthetic_batch(2)
    with pytest.raises(ValueError, match="'task' strings"):
        aug.forward(batch)
    aug._state_stats = None
    with pytest.raises(ValueError, match="observation.state statistics"):
        aug.forward(dict(batch, task=[TASK_DESCRIPTIONS["perpendicular"]] * 2))
    with pytest.raises(ValueError, match="mirror_augment_prob must be in"):
        tiny_config(mirror_augment_prob=1.5)
    with pytest.raises(ValueError, match="mirror_augment_scenarios"):
        tiny_config(mirror_augment_prob=0.5, mirror_augment_scenarios=["roundabout"])
    with pytest.raises(ValueError, match="steer bins symmetric"):
        ParkformerPolicy(tiny_config(steer_bins=[-1.0, 0.0, 0.5, 1.0], mirror_ensemble=True))
