"""ParkformerPolicy: inference API, decoding, checkpoints, validation, processors."""

import math
from types import SimpleNamespace

import pytest
import torch

from gym_parking.action_bins import ACTION_BINS_RELPATH, ActionBins, power_bins
from gym_parking.features import ACTION, OBS_BEV, OBS_GOAL, OBS_PEDESTRIANS, OBS_PEDESTRIANS_FUTURE, OBS_STATE
from lerobot_parkformer import ParkformerConfig, ParkformerPolicy, make_parkformer_pre_post_processors
from lerobot_parkformer.modeling_parkformer import GEAR_STATE_INDEX
from lerobot_parkformer.testing import observation, synthetic_batch, tiny_config


def _policy(**overrides):
    torch.manual_seed(0)
    return ParkformerPolicy(tiny_config(**overrides))


def _half_standing(seed):
    """An eval-mode policy and a 16-sample batch whose rows 0-7 stand and rows 8-15 drive at 1 m/s."""
    policy = _policy().eval()
    obs = observation(synthetic_batch(16, seed=seed))
    obs[OBS_STATE][:, 0] = torch.tensor([0.0] * 8 + [1.0] * 8)
    return policy, obs


def _in_bins(actions, bins):
    for axis, values in enumerate(bins.axis_values()):
        v = torch.tensor(values)
        assert ((actions[..., axis : axis + 1] - v).abs().min(-1).values < 1e-6).all()


def test_select_action_chunk_and_explain_shapes():
    policy = _policy()
    obs = observation(synthetic_batch(3))
    a = policy.select_action(obs)
    assert a.shape == (3, 3) and a.dtype == torch.float32
    chunk = policy.predict_action_chunk(obs)
    assert chunk.shape == (3, 4, 3)
    _in_bins(chunk, policy.config.action_bins)
    torch.testing.assert_close(chunk[:, 0], a)  # select_action executes the first predicted step
    ex = policy.explain(obs)
    cfg = policy.config
    assert ex["goal_attention"].shape == (3, cfg.n_heads, cfg.token_grid, cfg.token_grid)
    torch.testing.assert_close(ex["goal_attention_mean"].sum((-1, -2)), torch.ones(3))
    assert ex["pedestrian_prediction"].shape == (3, 4, 10, 2)
    assert ex["pedestrian_present"].shape == (3, 4)
    torch.testing.assert_close(ex["actions"], chunk)
    assert ex["bev_extent"].tolist() == [-10.0, 10.0, -10.0, 10.0]


def test_pedal_go_probability_matches_the_greedy_first_pedal():
    policy = _policy().eval()  # batch norm in eval mode, as at inference
    obs = observation(synthetic_batch(6))
    memory, _ = policy.model.encode(obs)
    probs = policy.model.first_pedal_distribution(memory)
    values = policy.model.tokenizer.axis_values(0)
    assert probs.shape == (6, len(values))
    torch.testing.assert_close(probs.sum(-1), torch.ones(6))
    # Greedy decoding's first pedal is the arg-max of this distribution.
    first = policy.predict_action_chunk(obs)[:, 0, 0]
    torch.testing.assert_close(values[probs.argmax(-1)], first)
    go = policy.pedal_go_probability(obs)
    torch.testing.assert_close(go, probs[:, values > 0].sum(-1))
    assert ((go >= 0) & (go <= 1)).all()
    assert len(policy._action_queue) == 0  # a probe, not a control step


def test_pedal_mass_decoding_picks_the_pedal_group_by_its_summed_probability():
    policy = _policy().eval()
    obs = observation(synthetic_batch(16, seed=3))
    memory, _ = policy.model.encode(obs)
    values = policy.model.tokenizer.axis_values(0)
    probs = policy.model.first_pedal_distribution(memory)
    go_mass = probs[:, values > 0].sum(-1)
    policy.config.decoding = "pedal_mass"
    first = policy.predict_action_chunk(obs)[:, 0, 0]
    # The chosen group follows the summed mass; inside it, the most probable bin.
    assert torch.equal(first > 0, go_mass > 0.5)
    best_go = values[probs.masked_fill(~(values > 0), -1).argmax(-1)]
    best_stop = values[probs.masked_fill(values > 0, -1).argmax(-1)]
    torch.testing.assert_close(first, torch.where(go_mass > 0.5, best_go, best_stop))
    # Wherever greedy's arg-max already lies in the group with the larger mass, the two decodings agree.
    policy.config.decoding = "greedy"
    greedy = policy.predict_action_chunk(obs)[:, 0, 0]
    same = (greedy > 0) == (go_mass > 0.5)
    torch.testing.assert_close(first[same], greedy[same])


def test_steer_mean_decoding_takes_the_bin_nearest_the_expected_steer():
    policy = _policy().eval()
    obs = observation(synthetic_batch(8, seed=4))
    model, tok = policy.model, policy.model.tokenizer
    greedy = policy.predict_action_chunk(obs)
    policy.config.decoding = "steer_mean"
    chunk = policy.predict_action_chunk(obs)
    _in_bins(chunk, policy.config.action_bins)
    # The first pedal is greedy's; the first steer is the bin nearest the expected value of its distribution.
    torch.testing.assert_close(chunk[:, 0, 0], greedy[:, 0, 0])
    memory, _ = model.encode(obs)
    bos = torch.full((8, 1), tok.bos_id, dtype=torch.long)
    pedal = (
        model.decoder(bos, memory)[:, 0].masked_fill(~tok.allowed[0], float("-inf")).argmax(-1, keepdim=True)
    )
    lo, hi = tok.id_range(1)
    probs = torch.softmax(model.decoder(torch.cat([bos, pedal], 1), memory)[:, 1, lo:hi], dim=-1)
    values = tok.axis_values(1)
    expected = probs @ values
    nearest = values[(expected[:, None] - values).abs().argmin(-1)]
    torch.testing.assert_close(chunk[:, 0, 1], nearest)


def test_steer_mean_decoding_of_a_symmetric_distribution_steers_straight():
    """A head whose steer distribution is two equal peaks at +-v: arg-max picks one side, the mean neither."""
    policy = _policy().eval()
    model, tok = policy.model, policy.model.tokenizer
    lo, hi = tok.id_range(1)
    values = tok.axis_values(1)
    assert torch.equal(values, -values.flip(0))  # the default bins are symmetric about 0
    bias = torch.zeros(tok.vocab_size)
    k = 2  # the peaks: the second bin from either end
    bias[lo + k] = bias[hi - 1 - k] = 8.0
    with torch.no_grad():
        model.decoder.head.weight.zero_()
        model.decoder.head.bias.copy_(bias)
    obs = observation(synthetic_batch(2))
    assert (
        policy.predict_action_chunk(obs)[..., 1] == values[k]
    ).all()  # greedy: the first of the tied peaks
    policy.config.decoding = "steer_mean"
    steer = policy.predict_action_chunk(obs)[..., 1]
    zero = values[values.abs().argmin()]
    assert (steer == zero).all()
    # One peak higher: the mean leans to it, between the peaks, not at the peak itself.
    bias[hi - 1 - k] = 9.0
    with torch.no_grad():
        model.decoder.head.bias.copy_(bias)
    steer = policy.predict_action_chunk(obs)[..., 1]
    p = torch.softmax(bias[lo:hi], dim=-1)
    torch.testing.assert_close(steer, values[((p @ values) - values).abs().argmin()].expand_as(steer))
    assert (steer > 0).all() and (steer < values[hi - lo - 1 - k]).all()
    # A window narrower than the peaks' distance: the mean of the arg-max's peak alone, which is the peak.
    policy.config.steer_mean_window = 0.5
    assert (policy.predict_action_chunk(obs)[..., 1] == values[hi - lo - 1 - k]).all()
    # Spread that peak over its neighbours, lopsided: the windowed mean leans inside the peak, to the heavier side.
    bias[hi - 1 - k] = 9.0
    bias[hi - 2 - k] = 8.5
    with torch.no_grad():
        model.decoder.head.bias.copy_(bias)
    steer = policy.predict_action_chunk(obs)[..., 1]
    near = (values - values[hi - lo - 1 - k]).abs() <= 0.5
    p = torch.softmax(bias[lo:hi].masked_fill(~near, float("-inf")), dim=-1)
    torch.testing.assert_close(steer, values[((p @ values) - values).abs().argmin()].expand_as(steer))
    assert (steer > values[hi - lo - 3 - k]).all()


def test_steer_mean_lock_snap_takes_the_lock_only_where_the_arg_max_and_the_mean_are_near_it():
    """A head peaked at full left lock with its tail inside: the mean falls short of the lock, the snap takes it;
    a mean farther from the lock than the threshold, or an arg-max short of the lock, keeps the plain mean."""
    policy = _policy().eval()
    model, tok = policy.model, policy.model.tokenizer
    lo, hi = tok.id_range(1)
    values = tok.axis_values(1)
    n = hi - lo
    obs = observation(synthetic_batch(2))

    def steer_with(bias_by_bin: dict[int, float], snap: float | None) -> torch.Tensor:
        bias = torch.zeros(tok.vocab_size)
        for k, v in bias_by_bin.items():
            bias[lo + k] = v
        with torch.no_grad():
            model.decoder.head.weight.zero_()
            model.decoder.head.bias.copy_(bias)
        policy.config.decoding = "steer_mean"
        policy.config.steer_mean_lock_snap = snap
        return policy.predict_action_chunk(obs)[..., 1]

    peaked = {n - 1: 8.0, n - 2: 7.5, n - 3: 7.0}  # the lock, then the two bins inside it
    plain = steer_with(peaked, None)
    assert (plain < 1.0).all() and (plain > values[n - 4]).all()  # the mean: inside the lock
    assert (steer_with(peaked, 0.8) == 1.0).all()
    assert torch.equal(steer_with(peaked, 1.0), plain)  # the mean is short of 1.0: no snap
    # Mirrored: the right lock.
    assert (steer_with({0: 8.0, 1: 7.5, 2: 7.0}, 0.8) == -1.0).all()
    # The lock is the arg-max, but half the mass sits far on the other side: the mean is near straight, kept.
    two_peaked = {n - 1: 8.0, 0: 7.9}
    mean = steer_with(two_peaked, None)
    assert mean.abs().max() < 0.2
    assert torch.equal(steer_with(two_peaked, 0.8), mean)
    # The arg-max short of the lock (the second bin in): the plain mean, whatever the snap.
    inside = {n - 2: 8.0, n - 1: 7.5, n - 3: 7.5}
    assert torch.equal(steer_with(inside, 0.5), steer_with(inside, None))


def test_steer_mean_lock_snap_needs_steer_mean_and_a_fraction_of_lock():
    with pytest.raises(ValueError, match="steer_mean_lock_snap refines decoding='steer_mean'"):
        tiny_config(steer_mean_lock_snap=0.8)
    for bad in (0.0, 1.5):
        with pytest.raises(ValueError, match=r"steer_mean_lock_snap must be in \(0, 1\]"):
            tiny_config(decoding="steer_mean", steer_mean_lock_snap=bad)


def test_steer_lead_steps_executes_a_later_steps_steer_with_the_steps_own_pedal_and_gear():
    policy = _policy().eval()
    obs = observation(synthetic_batch(8, seed=5))
    chunk = policy.predict_action_chunk(obs)  # (8, n_future_steps, 3), greedy
    assert (chunk[:, 0, 1] != chunk[:, 2, 1]).any()  # an untrained net: the steer moves along the chunk
    policy.config.steer_lead_steps = 2
    policy.reset()
    action = policy.select_action(obs)
    torch.testing.assert_close(action[:, 0], chunk[:, 0, 0])
    torch.testing.assert_close(action[:, 1], chunk[:, 2, 1])
    torch.testing.assert_close(action[:, 2], chunk[:, 0, 2])


def test_steer_lead_steps_must_fit_the_predicted_chunk():
    tiny_config(steer_lead_steps=3)  # 1 + 3 = n_future_steps
    for bad in (-1, 4):
        with pytest.raises(ValueError, match="steer_lead_steps must be >= 0"):
            tiny_config(steer_lead_steps=bad)


def _greedy_mean_and_split(policy, obs, option):
    """The greedy and the steer_mean chunks of ``obs``, then the chunk with the steer_mean ``option`` set False,
    which reads a raw state entry: refused without the state statistics, with an error naming the option."""
    greedy = policy.predict_action_chunk(obs)
    policy.config.decoding = "steer_mean"
    mean = policy.predict_action_chunk(obs)
    assert (mean[..., 1] != greedy[..., 1]).any(dim=1).all()  # an untrained net: every row's steer moves
    setattr(policy.config, option, False)
    with pytest.raises(ValueError, match=option):
        policy.predict_action_chunk(obs)
    policy._state_stats = (torch.zeros(4), torch.ones(4))  # normalized state = raw state
    return greedy, mean, policy.predict_action_chunk(obs)


def test_steer_mean_when_standing_false_keeps_a_standing_cars_steer_greedy():
    policy, obs = _half_standing(seed=6)
    greedy, mean, split = _greedy_mean_and_split(policy, obs, "steer_mean_when_standing")
    torch.testing.assert_close(split[:8], greedy[:8])  # standing: greedy, every token
    torch.testing.assert_close(split[8:], mean[8:])  # moving: the mean
    policy.reset()
    torch.testing.assert_close(policy.select_action(obs), split[:, 0])


def test_steer_mean_in_forward_false_keeps_a_forward_cars_steer_greedy():
    policy, obs = _half_standing(seed=7)
    # Each half (standing, moving): 4 cars in reverse gear, then 4 in forward.
    reverse = torch.tensor([True] * 4 + [False] * 4 + [True] * 4 + [False] * 4)
    obs[OBS_STATE][:, GEAR_STATE_INDEX] = reverse.float()
    greedy, mean, split = _greedy_mean_and_split(policy, obs, "steer_mean_in_forward")
    torch.testing.assert_close(split[~reverse], greedy[~reverse])  # forward gear: greedy, every token
    torch.testing.assert_close(split[reverse], mean[reverse])  # reverse gear: the mean
    # With steer_mean_when_standing=False as well, only the moving reversing cars (rows 8-11) take the mean.
    policy.config.steer_mean_when_standing = False
    both = policy.predict_action_chunk(obs)
    moving_reverse = reverse & (torch.arange(16) >= 8)
    torch.testing.assert_close(both[moving_reverse], mean[moving_reverse])
    torch.testing.assert_close(both[~moving_reverse], greedy[~moving_reverse])


def test_pedal_mean_moving_takes_the_expected_pedal_of_a_moving_car_only():
    policy, obs = _half_standing(seed=8)  # rows 0-7 stand, 8-15 drive at 1 m/s
    model, tok = policy.model, policy.model.tokenizer
    greedy = policy.predict_action_chunk(obs)
    policy.config.pedal_mean_moving = True
    with pytest.raises(ValueError, match="pedal_mean_moving"):  # reads the raw speed
        policy.predict_action_chunk(obs)
    policy._state_stats = (torch.zeros(4), torch.ones(4))  # normalized state = raw state
    chunk = policy.predict_action_chunk(obs)
    _in_bins(chunk, policy.config.action_bins)
    torch.testing.assert_close(chunk[:8], greedy[:8])  # standing: greedy, every token
    memory, _ = model.encode(obs)
    values = tok.axis_values(0)
    expected = model.first_pedal_distribution(memory) @ values
    nearest = values[(expected[:, None] - values).abs().argmin(-1)]
    torch.testing.assert_close(chunk[8:, 0, 0], nearest[8:])
    assert (chunk[8:, 0, 0] != greedy[8:, 0, 0]).any()  # an untrained net: the mean moves some pedals
    policy.reset()
    torch.testing.assert_close(policy.select_action(obs), chunk[:, 0])


def test_pedal_mean_moving_coasts_where_the_network_splits_between_throttle_and_brake():
    """A head with 60 % on one throttle bin and 40 % on the full brake: arg-max throttles, the mean coasts."""
    policy, obs = _half_standing(seed=9)
    policy._state_stats = (torch.zeros(4), torch.ones(4))
    model, tok = policy.model, policy.model.tokenizer
    values = tok.axis_values(0)
    go = int((values - 0.49).abs().argmin())
    bias = torch.zeros(tok.vocab_size)
    bias[: values.shape[0]] = -40.0  # every pedal bin but two carries no mass
    bias[go], bias[0] = math.log(0.6), math.log(0.4)  # bin 0 is the full brake, -1
    with torch.no_grad():
        model.decoder.head.weight.zero_()
        model.decoder.head.bias.copy_(bias)
    assert (policy.predict_action_chunk(obs)[..., 0] == values[go]).all()  # greedy throttles, every row
    policy.config.pedal_mean_moving = True
    pedal = policy.predict_action_chunk(obs)[..., 0]
    assert (pedal[:8] == values[go]).all()  # a standing car pulls away as before
    mean = 0.6 * values[go] - 0.4
    assert (pedal[8:] == values[(mean - values).abs().argmin()]).all() and (pedal[8:] < 0).all()
    # Throttle only: that throttle shrinks as before; a brake is never softened (the full brake heavier, 60 %).
    policy.config.pedal_mean_throttle_only = True
    torch.testing.assert_close(policy.predict_action_chunk(obs)[..., 0], pedal)
    bias[go], bias[0] = math.log(0.4), math.log(0.6)
    with torch.no_grad():
        model.decoder.head.bias.copy_(bias)
    assert (policy.predict_action_chunk(obs)[..., 0] == -1.0).all()
    policy.config.pedal_mean_throttle_only = False
    softened = policy.predict_action_chunk(obs)[..., 0]
    assert (softened[8:] > -1.0).all() and (softened[:8] == -1.0).all()


def test_pedal_mean_moving_needs_a_decoding_that_leaves_the_pedal_greedy():
    for decoding in ("pedal_mass", "sample", "sample_standing"):
        with pytest.raises(ValueError, match="pedal_mean_moving"):
            tiny_config(pedal_mean_moving=True, decoding=decoding)
    tiny_config(pedal_mean_moving=True, decoding="steer_mean")
    with pytest.raises(ValueError, match="pedal_mean_throttle_only"):
        tiny_config(pedal_mean_throttle_only=True)


def test_steer_mean_window_must_be_positive():
    with pytest.raises(ValueError, match="steer_mean_window"):
        tiny_config(steer_mean_window=0.0)


def test_sample_standing_decoding_samples_only_a_standing_cars_first_pedal():
    policy, obs = _half_standing(seed=5)
    greedy = policy.predict_action_chunk(obs)
    policy.config.decoding = "sample_standing"
    # The raw speed is read through the state statistics: without them the error names the option.
    with pytest.raises(ValueError, match="sample_standing"):
        policy.predict_action_chunk(obs)
    policy._state_stats = (torch.zeros(4), torch.ones(4))  # normalized state = raw state
    policy.config.temperature = 50.0  # nearly uniform: a sampled pedal differs from the arg-max
    g = torch.Generator().manual_seed(0)
    sampled = policy.predict_action_chunk(obs, generator=g)
    torch.testing.assert_close(sampled[8:], greedy[8:])  # a moving car decodes exactly as greedy
    assert (sampled[:8, 0, 0] != greedy[:8, 0, 0]).any()
    _in_bins(sampled, policy.config.action_bins)
    # Near zero temperature the draw is the arg-max again.
    policy.config.temperature = 1e-4
    torch.testing.assert_close(policy.predict_action_chunk(obs, generator=g), greedy)
    # select_action goes through the same decoding.
    policy.config.temperature = 50.0
    policy.reset()
    g = torch.Generator().manual_seed(0)
    torch.testing.assert_close(policy.select_action(obs, generator=g)[8:], greedy[8:, 0])


def test_action_queue_and_reset():
    policy = _policy(n_action_steps=2)
    obs = observation(synthetic_batch(2))
    chunk = policy.predict_action_chunk(obs)
    first = policy.select_action(obs)
    assert len(policy._action_queue) == 1
    # The second call must come from the queue: feeding a different observation does not change it.
    second = policy.select_action(observation(synthetic_batch(2, seed=7)))
    torch.testing.assert_close(torch.stack([first, second], 1), chunk[:, :2])
    policy.select_action(obs)
    policy.reset()
    assert len(policy._action_queue) == 0


def _train_toy(policy, batch, max_steps=400):
    opt = torch.optim.Adam(policy.parameters(), lr=2e-3)
    policy.train()
    for _ in range(max_steps):
        loss, info = policy(batch)
        opt.zero_grad()
        loss.backward()
        opt.step()
        if info["token_acc"] == 1.0 and info["ctrl_loss"] < 0.05:
            break
    policy.eval()
    return info


def _decode_without_cache(model, memory, n_tokens):
    """Reference greedy decoding that recomputes the whole prefix at every step (no KV cache)."""
    tok = model.tokenizer
    seq = torch.full((memory.shape[0], 1), tok.bos_id, dtype=torch.long)
    for s in range(n_tokens):
        logits = model.decoder(seq, memory)[:, -1].masked_fill(~tok.allowed[s], float("-inf"))
        seq = torch.cat([seq, logits.argmax(-1, keepdim=True)], dim=1)
    return seq[:, 1:]


def test_autoregressive_decoding_equals_teacher_forced_argmax_on_trained_toy():
    policy = _policy(perception="bev_gt")
    batch = synthetic_batch(4, bins=policy.config.action_bins)
    info = _train_toy(policy, batch)
    assert info["token_acc"] == 1.0, info
    model, tok = policy.model, policy.model.tokenizer
    with torch.no_grad():
        memory, _ = model.encode(batch)
        n = 3 * policy.config.n_future_steps
        ar = model.decoder.generate(memory, tok.bos_id, tok.allowed, n)
        gt = tok.encode(batch[ACTION])[:, 1:-1]
        torch.testing.assert_close(ar, gt)
        # Teacher forcing on the generated prefix gives the same argmax at every position...
        prefix = torch.cat([torch.full((4, 1), tok.bos_id), ar[:, :-1]], dim=1)
        tf = model.decoder(prefix, memory).masked_fill(~tok.allowed[:n], float("-inf")).argmax(-1)
        torch.testing.assert_close(tf, ar)
        # ... and so does decoding without the KV cache.
        torch.testing.assert_close(_decode_without_cache(model, memory, n), ar)
    torch.testing.assert_close(policy.predict_action_chunk(observation(batch)), batch[ACTION])


def test_kv_cache_matches_recomputation_on_untrained_model():
    policy = _policy()
    batch = synthetic_batch(3)
    with torch.no_grad():
        memory, _ = policy.model.encode(batch)
        tok = policy.model.tokenizer
        ar = policy.model.decoder.generate(memory, tok.bos_id, tok.allowed, 13)
        torch.testing.assert_close(_decode_without_cache(policy.model, memory, 13), ar)
    assert (ar[:, -1] == tok.eos_id).all()


def test_sampling_option():
    policy = _policy(decoding="sample", temperature=1e-4)
    obs = observation(synthetic_batch(2))
    sampled = policy.predict_action_chunk(obs, generator=torch.Generator().manual_seed(0))
    policy.config.decoding = "greedy"
    torch.testing.assert_close(sampled, policy.predict_action_chunk(obs))  # T -> 0 is greedy
    policy.config.decoding, policy.config.temperature = "sample", 5.0
    hot = [policy.predict_action_chunk(obs, generator=torch.Generator().manual_seed(s)) for s in range(3)]
    _in_bins(hot[0], policy.config.action_bins)
    assert not all(torch.equal(hot[0], h) for h in hot[1:])


def test_save_and_load_give_identical_actions(tmp_path):
    policy = _policy(steer_bins=list(power_bins(21, 1.5)))
    batch = synthetic_batch(2, bins=policy.config.action_bins)
    _train_toy(policy, batch, max_steps=3)  # move the weights (and BatchNorm statistics) off their init
    obs = observation(batch)
    expected = policy.predict_action_chunk(obs)
    policy.save_pretrained(tmp_path)
    loaded = ParkformerPolicy.from_pretrained(tmp_path)
    assert loaded.config.steer_bins == policy.config.steer_bins
    torch.testing.assert_close(loaded.predict_action_chunk(obs), expected, rtol=0, atol=0)
    torch.testing.assert_close(loaded.select_action(obs), expected[:, 0], rtol=0, atol=0)


def test_invalid_batches_name_the_feature():
    policy = _policy()
    obs = observation(synthetic_batch(2))
    missing = {k: v for k, v in obs.items() if k != "observation.images.left"}
    with pytest.raises(ValueError, match=r"observation\.images\.left"):
        policy.select_action(missing)
    with pytest.raises(ValueError, match=r"observation\.goal"):
        policy.select_action({**obs, OBS_GOAL: torch.zeros(2, 2)})
    with pytest.raises(ValueError, match=r"observation\.pedestrians"):
        policy.select_action({**obs, OBS_PEDESTRIANS: torch.zeros(2, 4, 10, 5)})
    with pytest.raises(ValueError, match=r"observation\.images\.front"):
        policy.select_action({**obs, "observation.images.front": torch.zeros(2, 3, 32, 32)})
    with pytest.raises(ValueError, match=r"observation\.state"):
        policy.select_action({k: v for k, v in obs.items() if k != OBS_STATE})
    with pytest.raises(ValueError, match=r"observation\.bev.*--env\.bev=true"):
        _policy(perception="bev_gt").select_action({k: v for k, v in obs.items() if k != OBS_BEV})
    # Without pedestrians the feature is not needed.
    _policy(use_pedestrians=False).select_action({k: v for k, v in obs.items() if k != OBS_PEDESTRIANS})
    with pytest.raises(ValueError, match="input features"):
        cfg = tiny_config()
        cfg.input_features.pop("observation.images.rear")
        ParkformerPolicy(cfg)


def test_bins_are_read_from_the_dataset_metadata(tmp_path):
    bins = ActionBins(throttle_brake=power_bins(9, 2.0), steer=power_bins(15, 2.0))
    (tmp_path / "meta").mkdir()
    bins.save(tmp_path / ACTION_BINS_RELPATH)
    policy = ParkformerPolicy(tiny_config(), dataset_meta=SimpleNamespace(root=tmp_path))
    assert policy.config.action_bins == bins
    assert policy.model.tokenizer.vocab_size == 9 + 15 + 2 + 3
    _in_bins(policy.predict_action_chunk(observation(synthetic_batch(2))), bins)
    # Opting out keeps the config's bins.
    kept = ParkformerPolicy(
        tiny_config(action_bins_from_dataset=False), dataset_meta=SimpleNamespace(root=tmp_path)
    )
    assert kept.config.action_bins == ActionBins()


def test_processor_normalizes_state_only_and_round_trips(tmp_path):
    cfg = tiny_config()
    batch = synthetic_batch(2)
    stats = {
        OBS_STATE: {"mean": torch.full((4,), 1.0), "std": torch.full((4,), 2.0)},
        OBS_GOAL: {"mean": torch.full((3,), 5.0), "std": torch.full((3,), 9.0)},
        OBS_PEDESTRIANS: {"mean": torch.full((7,), 5.0), "std": torch.full((7,), 9.0)},
        ACTION: {"mean": torch.full((3,), 5.0), "std": torch.full((3,), 9.0)},
    }
    pre, post = make_parkformer_pre_post_processors(cfg, dataset_stats=stats)
    out = pre(dict(batch))
    torch.testing.assert_close(out[OBS_STATE], (batch[OBS_STATE] - 1.0) / 2.0)
    for key in (OBS_GOAL, OBS_PEDESTRIANS, OBS_PEDESTRIANS_FUTURE, "observation.images.left", ACTION):
        torch.testing.assert_close(out[key], batch[key])  # geometry and tokens untouched
    torch.testing.assert_close(post(batch[ACTION][:, 0]), batch[ACTION][:, 0])
    pre.save_pretrained(tmp_path)
    from lerobot.processor import PolicyProcessorPipeline

    reloaded = PolicyProcessorPipeline.from_pretrained(tmp_path, config_filename="policy_preprocessor.json")
    torch.testing.assert_close(reloaded(dict(batch))[OBS_STATE], out[OBS_STATE])
    torch.testing.assert_close(reloaded(dict(batch))[OBS_GOAL], batch[OBS_GOAL])


def test_scheduler_preset_is_lerobots_cosine_with_warmup():
    assert tiny_config().get_scheduler_preset() is None  # constant learning rate by default
    cfg = tiny_config(scheduler_warmup_steps=10)
    policy = ParkformerPolicy(cfg)
    optimizer = cfg.get_optimizer_preset().build(policy.get_optim_params())
    scheduler = cfg.get_scheduler_preset().build(optimizer, num_training_steps=100)
    lrs = []
    for _ in range(100):
        lrs.append(optimizer.param_groups[0]["lr"])
        optimizer.step()
        scheduler.step()
    peak = cfg.optimizer_lr
    assert lrs[0] == 0.0 and abs(lrs[10] - peak) < 1e-12  # linear warm-up to the configured rate ...
    assert (
        all(a >= b for a, b in zip(lrs[10:], lrs[11:], strict=False)) and lrs[-1] < 0.01 * peak
    )  # ... cosine to 0


def test_hold_loss_weight_reweights_full_brake_chunks():
    torch.manual_seed(0)
    policy = _policy()
    policy.eval()  # no dropout: the same batch gives the same loss
    batch = synthetic_batch(3)
    batch[ACTION][:2, :, 0] = -1.0  # samples 0 and 1: full brake over the whole chunk (holds)
    batch[ACTION][2, :, 0] = 0.5
    plain, _ = policy.forward(batch)
    # The default weight (1) is the plain mean cross-entropy over the non-pad tokens.
    memory, _ = policy.model.encode(batch, with_future=True)
    tokens = policy.model.tokenizer.encode(batch[ACTION], batch[f"{ACTION}_is_pad"])
    logits = policy.model.decoder(tokens[:, :-1], memory)
    ce = torch.nn.functional.cross_entropy(logits.transpose(1, 2), tokens[:, 1:])
    torch.testing.assert_close(plain - policy.config.ped_loss_weight * _ped_loss(policy, batch), ce)
    # Weight 0 leaves only the non-hold sample's tokens.
    policy.config.hold_loss_weight = 0.0
    only_moving, info = policy.forward(batch)
    sample_ce = torch.nn.functional.cross_entropy(logits[2:].transpose(1, 2), tokens[2:, 1:])
    torch.testing.assert_close(info["ctrl_loss"], sample_ce.item(), rtol=1e-5, atol=1e-5)


def _per_sample_ctrl_loss(policy, batch):
    """(B,) unweighted control CE per sample (every synthetic sample has the same number of tokens)."""
    memory, _ = policy.model.encode(batch, with_future=True)
    tokens = policy.model.tokenizer.encode(batch[ACTION], batch[f"{ACTION}_is_pad"])
    logits = policy.model.decoder(tokens[:, :-1], memory)
    return torch.nn.functional.cross_entropy(logits.transpose(1, 2), tokens[:, 1:], reduction="none").mean(1)


def test_yield_loss_weight_reweights_braking_near_pedestrians():
    torch.manual_seed(0)
    policy = _policy()
    policy.eval()
    batch = synthetic_batch(3)
    batch[ACTION][:, :, 0] = 0.5
    batch[ACTION][0, 0, 0] = -1.0  # sample 0: brakes now with a pedestrian 2 m ahead -> a yield sample
    batch[ACTION][1, 0, 0] = -1.0  # sample 1: brakes now, its only pedestrian 10 m away -> not one
    peds = torch.zeros_like(batch[OBS_PEDESTRIANS])
    peds[0, 0, -1] = torch.tensor([2.0, 0.0, 0, 0, 0, 0, 1.0])
    peds[1, 0, -1] = torch.tensor([10.0, 0.0, 0, 0, 0, 0, 1.0])
    peds[2, 0, -1] = torch.tensor([1.0, 1.0, 0, 0, 0, 0, 1.0])  # close, but sample 2 does not brake
    batch[OBS_PEDESTRIANS] = peds
    per_sample = _per_sample_ctrl_loss(policy, batch)
    policy.config.yield_loss_weight = 4.0
    _, info = policy.forward(batch)
    expected = (4.0 * per_sample[0] + per_sample[1] + per_sample[2]) / 6.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)
    # near_pedestrian_loss_weight weights both close samples (0 brakes, 2 does not) and multiplies the yield weight.
    policy.config.near_pedestrian_loss_weight = 2.0
    _, info = policy.forward(batch)
    expected = (8.0 * per_sample[0] + per_sample[1] + 2.0 * per_sample[2]) / 11.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)
    # A radius of 1.5 m leaves sample 2 (1.41 m away) as the only close one, and it does not brake.
    policy.config.yield_radius_m = 1.5
    _, info = policy.forward(batch)
    expected = (per_sample[0] + per_sample[1] + 2.0 * per_sample[2]) / 4.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)


def _policy_with_state_stats(mean: list[float], std: list[float], **config) -> ParkformerPolicy:
    """A tiny policy in eval mode, built with ``observation.state`` statistics as lerobot-train passes them."""
    torch.manual_seed(0)
    stats = {OBS_STATE: {"mean": torch.tensor(mean), "std": torch.tensor(std)}}
    return ParkformerPolicy(tiny_config(**config), dataset_stats=stats).eval()


def test_go_loss_weight_reweights_pulling_away_from_a_standstill():
    policy = _policy_with_state_stats([0.5, 0.0, 0.0, 0.5], [2.0, 1.0, 1.0, 0.5])
    batch = synthetic_batch(3)
    batch[ACTION][:, :, 0] = 0.5
    state = batch[OBS_STATE]
    state[:, 0] = (torch.tensor([0.0, 0.0, 1.0]) - 0.5) / 2.0  # normalized speeds of 0, 0 and 1 m/s
    batch[ACTION][1, 0, 0] = -1.0  # sample 1 stands and keeps braking: a hold, not a go
    per_sample = _per_sample_ctrl_loss(policy, batch)
    policy.config.go_loss_weight = 3.0
    _, info = policy.forward(batch)
    # Only sample 0 stands (raw speed 0 m/s after undoing the normalization) and does not brake.
    expected = (3.0 * per_sample[0] + per_sample[1] + per_sample[2]) / 5.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)
    # Without the dataset's statistics the standing samples cannot be told: a clear error, not a silent no-op.
    blind = ParkformerPolicy(tiny_config(go_loss_weight=3.0))
    with pytest.raises(ValueError, match="go_loss_weight needs the dataset's observation.state statistics"):
        blind.forward(batch)


def test_steer_change_loss_weight_reweights_samples_where_the_command_leaves_the_wheel_angle():
    from lerobot_parkformer.modeling_parkformer import MAX_STEER_RAD, STEER_STATE_INDEX

    policy = _policy_with_state_stats([0.5, 0.0, 0.1, 0.5], [2.0, 1.0, 0.3, 0.5])
    batch = synthetic_batch(3, bins=policy.config.action_bins)
    wheel = torch.tensor([0.0, 0.5, -1.0]) * MAX_STEER_RAD  # raw angles: straight, half lock, full right lock
    batch[OBS_STATE][:, STEER_STATE_INDEX] = (wheel - 0.1) / 0.3
    batch[ACTION][:, 0, 1] = torch.tensor([0.0, 1.0, -0.81])  # 0, 0.5 and 0.19 of full lock away
    per_sample = _per_sample_ctrl_loss(policy, batch)
    policy.config.steer_change_loss_weight = 3.0
    _, info = policy.forward(batch)
    # Only sample 1 asks the wheel to move by more than the threshold (0.25 of full lock).
    expected = (per_sample[0] + 3.0 * per_sample[1] + per_sample[2]) / 5.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)
    policy.config.steer_change_threshold = 0.1  # now sample 2 is a keyframe too
    _, info = policy.forward(batch)
    expected = (per_sample[0] + 3.0 * per_sample[1] + 3.0 * per_sample[2]) / 7.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)
    blind = ParkformerPolicy(tiny_config(steer_change_loss_weight=3.0))
    with pytest.raises(ValueError, match="steer_change_loss_weight needs the dataset's observation.state"):
        blind.forward(batch)
    with pytest.raises(ValueError, match="steer_change_threshold"):
        tiny_config(steer_change_threshold=0.0)
    with pytest.raises(ValueError, match="steer_change_loss_weight must be >= 0"):
        tiny_config(steer_change_loss_weight=-1.0)


def test_brake_onset_loss_weight_reweights_the_first_full_brake_of_a_moving_car():
    policy = _policy_with_state_stats([0.5, 0.0, 0.0, 0.5], [2.0, 1.5, 1.0, 0.5])
    batch = synthetic_batch(5, bins=policy.config.action_bins)
    batch[ACTION][:, :, 0] = 0.5
    batch[ACTION][:4, 0, 0] = -1.0  # samples 0-3 ask for a full brake now, sample 4 for throttle
    speed = torch.tensor([2.0, 2.0, -1.5, 0.0, 2.0])  # m/s; sample 2 reverses, sample 3 stands
    accel = torch.tensor([0.5, -5.0, -1.0, 0.0, 0.0])  # m/s^2; sample 1 already brakes hard
    batch[OBS_STATE][:, 0] = (speed - 0.5) / 2.0
    batch[OBS_STATE][:, 1] = (accel - 0.0) / 1.5
    per_sample = _per_sample_ctrl_loss(policy, batch)
    policy.config.brake_onset_loss_weight = 4.0
    _, info = policy.forward(batch)
    # Onsets: sample 0 (moving forward, accelerating), sample 2 (reversing; -1 m/s^2 along the heading speeds a
    # reversing car up). Not: sample 1 (decelerating at 5 m/s^2 already), 3 (standing), 4 (no brake).
    expected = (
        4.0 * per_sample[0] + per_sample[1] + 4.0 * per_sample[2] + per_sample[3] + per_sample[4]
    ) / 11.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)
    # A reversing car slowing down (positive acceleration) at 3 m/s^2 already brakes: no onset.
    batch[OBS_STATE][2, 1] = (3.0 - 0.0) / 1.5
    policy.config.brake_onset_loss_weight = 1.0
    per_sample = _per_sample_ctrl_loss(policy, batch)  # the state is an input: the losses change with it
    policy.config.brake_onset_loss_weight = 4.0
    _, info = policy.forward(batch)
    expected = (4.0 * per_sample[0] + per_sample[1] + per_sample[2] + per_sample[3] + per_sample[4]) / 8.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)
    # Yield onsets only: a walker 3 m ahead of sample 0 and one 8 m away from sample 4 (outside yield_radius_m).
    peds = torch.zeros_like(batch[OBS_PEDESTRIANS])
    peds[0, 0, :, 0], peds[0, 0, :, -1] = 3.0, 1.0
    peds[4, 0, :, 0], peds[4, 0, :, -1] = 8.0, 1.0
    batch[OBS_PEDESTRIANS] = peds
    policy.config.brake_onset_loss_weight = 1.0
    per_sample = _per_sample_ctrl_loss(policy, batch)
    policy.config.brake_onset_loss_weight = 4.0
    policy.config.brake_onset_near_pedestrian = True
    _, info = policy.forward(batch)
    expected = (4.0 * per_sample[0] + per_sample[1] + per_sample[2] + per_sample[3] + per_sample[4]) / 8.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)
    peds[0, 0, :, -1] = 0.0  # the walker gone (masked out): no yield onset left, plain cross-entropy
    policy.config.brake_onset_loss_weight, policy.config.brake_onset_near_pedestrian = 1.0, False
    # The pedestrians are an input: the losses change with them.
    per_sample = _per_sample_ctrl_loss(policy, batch)
    policy.config.brake_onset_loss_weight, policy.config.brake_onset_near_pedestrian = 4.0, True
    _, info = policy.forward(batch)
    torch.testing.assert_close(info["ctrl_loss"], per_sample.mean().item(), rtol=1e-5, atol=1e-5)
    # The w/o-pedestrian ablation trains without the pedestrian input: then the walkers cannot be told.
    no_ped = _policy_with_state_stats(
        [0.5, 0.0, 0.0, 0.5],
        [2.0, 1.5, 1.0, 0.5],
        use_pedestrians=False,
        brake_onset_loss_weight=4.0,
        brake_onset_near_pedestrian=True,
    )
    with pytest.raises(ValueError, match="brake_onset_near_pedestrian needs 'observation.pedestrians'"):
        no_ped.forward({k: v for k, v in batch.items() if k != OBS_PEDESTRIANS})
    with pytest.raises(ValueError, match="brake_onset_near_pedestrian selects onsets"):
        tiny_config(brake_onset_near_pedestrian=True)
    blind = ParkformerPolicy(tiny_config(brake_onset_loss_weight=4.0))
    with pytest.raises(ValueError, match="brake_onset_loss_weight needs the dataset's observation.state"):
        blind.forward(batch)
    with pytest.raises(ValueError, match="brake_onset_decel"):
        tiny_config(brake_onset_decel=0.0)
    with pytest.raises(ValueError, match="brake_onset_loss_weight must be >= 0"):
        tiny_config(brake_onset_loss_weight=-1.0)


def test_start_loss_weight_reweights_the_first_second_of_an_episode():
    torch.manual_seed(0)
    policy = _policy()
    policy.eval()
    batch = synthetic_batch(3)
    batch[ACTION][:, :, 0] = 0.5
    per_sample = _per_sample_ctrl_loss(policy, batch)
    policy.config.start_loss_weight = 3.0
    # Without the timestamps the starts cannot be told: a clear error, not a silent no-op.
    with pytest.raises(ValueError, match="start_loss_weight needs the batch's 'timestamp'"):
        policy.forward(batch)
    # Frames 0 and 9 (0.0 s, 0.9 s) are in the first second; frame 10 (1.0 s, as float32) is not.
    batch["timestamp"] = torch.tensor([0.0, 0.9, 1.0], dtype=torch.float32)
    _, info = policy.forward(batch)
    expected = (3.0 * per_sample[0] + 3.0 * per_sample[1] + per_sample[2]) / 7.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)
    policy.config.start_loss_seconds = 0.5
    _, info = policy.forward(batch)
    expected = (3.0 * per_sample[0] + per_sample[1] + per_sample[2]) / 5.0
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)


def test_steer_only_from_episode_trains_only_the_steer_tokens_of_late_episodes():
    torch.manual_seed(0)
    policy = _policy()
    policy.eval()
    batch = synthetic_batch(3)
    memory, _ = policy.model.encode(batch, with_future=True)
    tokens = policy.model.tokenizer.encode(batch[ACTION], batch[f"{ACTION}_is_pad"])
    logits = policy.model.decoder(tokens[:, :-1], memory)
    per_token = torch.nn.functional.cross_entropy(logits.transpose(1, 2), tokens[:, 1:], reduction="none")
    n_pos = per_token.shape[1]
    steer = [p for p in range(n_pos - 1) if p % 3 == 1]
    assert len(steer) == policy.config.n_future_steps
    policy.config.steer_only_from_episode = 5
    # Without the episode indices the late episodes cannot be told: a clear error, not a silent no-op.
    with pytest.raises(KeyError, match="steer_only_from_episode needs the batch's 'episode_index'"):
        policy.forward(batch)
    # Sample 1 is from episode 5 (steer tokens only), samples 0 and 2 from episodes 4 and 0 (every token).
    batch["episode_index"] = torch.tensor([4, 5, 0])
    _, info = policy.forward(batch)
    expected = (per_token[0].sum() + per_token[1, steer].sum() + per_token[2].sum()) / (
        2 * n_pos + len(steer)
    )
    torch.testing.assert_close(info["ctrl_loss"], expected.item(), rtol=1e-5, atol=1e-5)
    # Every sample late: the loss is the mean of the steer tokens' losses.
    policy.config.steer_only_from_episode = 0
    _, info = policy.forward(batch)
    torch.testing.assert_close(info["ctrl_loss"], per_token[:, steer].mean().item(), rtol=1e-5, atol=1e-5)
    with pytest.raises(ValueError, match="steer_only_from_episode"):
        ParkformerConfig(steer_only_from_episode=-1)


def test_a_target_concat_policy_warm_starts_from_a_cross_attention_checkpoint():
    cross = _policy()
    concat = _policy(goal_fusion="concat")
    missing, unexpected = concat.load_state_dict(cross.state_dict(), strict=False)
    assert missing == []
    assert unexpected and all(k.startswith("model.goal_attn.") for k in unexpected)
    w_cross = cross.model.bev_encoder.net[0][0].weight
    w_concat = concat.model.bev_encoder.net[0][0].weight
    assert w_concat.shape[1] == w_cross.shape[1] + 1
    torch.testing.assert_close(w_concat[:, :-1], w_cross)
    assert torch.count_nonzero(w_concat[:, -1]) == 0  # the goal channel starts with no say
    # A same-shape state dict (a concat checkpoint) loads as it is.
    again = _policy(goal_fusion="concat")
    again.load_state_dict(concat.state_dict())
    torch.testing.assert_close(again.model.bev_encoder.net[0][0].weight, w_concat)


def test_negative_loss_weights_are_rejected():
    with pytest.raises(ValueError, match="yield_loss_weight"):
        ParkformerConfig(yield_loss_weight=-1.0)
    with pytest.raises(ValueError, match="near_pedestrian_loss_weight"):
        ParkformerConfig(near_pedestrian_loss_weight=-0.5)
    with pytest.raises(ValueError, match="yield_radius_m"):
        ParkformerConfig(yield_radius_m=0.0)
    with pytest.raises(ValueError, match="go_loss_weight"):
        ParkformerConfig(go_loss_weight=-1.0)
    with pytest.raises(ValueError, match="start_loss_weight"):
        ParkformerConfig(start_loss_weight=-1.0)
    with pytest.raises(ValueError, match="start_loss_seconds"):
        ParkformerConfig(start_loss_seconds=0.0)


def test_ego_state_knockout_removes_the_entry_from_the_policy():
    policy = _policy()
    knocked = _policy(ego_state_knockout=[1])
    knocked.load_state_dict(policy.state_dict())  # same shapes: it can fine-tune the other's checkpoint
    policy.eval()
    knocked.eval()
    batch = synthetic_batch(2)
    other = {k: v.clone() if torch.is_tensor(v) else v for k, v in batch.items()}
    other[OBS_STATE][:, 1] += 3.0  # a different acceleration
    with torch.no_grad():
        differ = policy.model.encode(batch)[0] - policy.model.encode(other)[0]
        same = knocked.model.encode(batch)[0] - knocked.model.encode(other)[0]
        speed = {k: v.clone() if torch.is_tensor(v) else v for k, v in batch.items()}
        speed[OBS_STATE][:, 0] += 3.0
        still_used = knocked.model.encode(batch)[0] - knocked.model.encode(speed)[0]
    assert differ.abs().max() > 1e-4  # the acceleration matters by default
    assert same.abs().max() < 1e-6
    assert still_used.abs().max() > 1e-4  # the other entries still do
    with pytest.raises(ValueError, match="ego_state_knockout"):
        ParkformerConfig(ego_state_indices=[0, 2, 3], ego_state_knockout=[1])


def test_ego_state_noise_is_training_only_and_per_entry():
    noisy = _policy(ego_state_noise_std=[0.0, 0.0, 0.5, 0.0], dropout=0.0)
    clean = _policy(dropout=0.0)
    clean.load_state_dict(noisy.state_dict())  # the same weights, no noise
    batch = synthetic_batch(2)
    seen = []
    noisy.model.motion.ego_mlp.register_forward_pre_hook(lambda _m, args: seen.append(args[0].clone()))
    clean.model.motion.ego_mlp.register_forward_pre_hook(lambda _m, args: seen.append(args[0].clone()))
    noisy.train()
    clean.train()
    with torch.no_grad():
        torch.manual_seed(0)
        first = noisy.model.encode(batch)[0]
        torch.manual_seed(1)
        second = noisy.model.encode(batch)[0]
        torch.manual_seed(1)
        again = noisy.model.encode(batch)[0]
        clean.model.encode(batch)
    assert (first - second).abs().max() > 1e-4  # training draws new noise
    assert torch.equal(second, again)  # from torch's seeded generator
    noised_in, clean_in = seen[0], seen[-1]
    differs = (noised_in - clean_in).abs() > 1e-6  # (B, S)
    assert differs[:, 2].all() and not differs[:, [0, 1, 3]].any()  # only the steer entry is noised
    # Again: the training passes above moved the two networks' norm statistics apart.
    clean.load_state_dict(noisy.state_dict())
    noisy.eval()
    clean.eval()
    with torch.no_grad():  # evaluation sees the clean state
        assert torch.equal(noisy.model.encode(batch)[0], clean.model.encode(batch)[0])
    with pytest.raises(ValueError, match="ego_state_noise_std"):
        ParkformerConfig(ego_state_noise_std=[0.5])
    with pytest.raises(ValueError, match="ego_state_noise_std"):
        ParkformerConfig(ego_state_noise_std=[0.0, -1.0, 0.0, 0.0])


def test_the_papers_ego_state_reads_speed_and_acceleration_only():
    paper = _policy(ego_state_indices=[0, 1])
    paper.eval()
    assert paper.model.motion.ego_mlp.net[0].in_features == 2
    batch = synthetic_batch(2)
    other = {k: v.clone() if torch.is_tensor(v) else v for k, v in batch.items()}
    other[OBS_STATE][:, 2:] += 3.0  # another steer angle and gear: not inputs
    faster = {k: v.clone() if torch.is_tensor(v) else v for k, v in batch.items()}
    faster[OBS_STATE][:, 0] += 3.0
    with torch.no_grad():
        assert (paper.model.encode(batch)[0] - paper.model.encode(other)[0]).abs().max() < 1e-6
        assert (paper.model.encode(batch)[0] - paper.model.encode(faster)[0]).abs().max() > 1e-4
    loss, _ = paper.forward(batch)
    assert torch.isfinite(loss)


def _ped_loss(policy, batch):
    from lerobot_parkformer.pedestrian import trajectory_loss

    _, aux = policy.model.encode(batch, with_future=True)
    return trajectory_loss(aux["ped_pred"], batch[OBS_PEDESTRIANS_FUTURE].float(), aux["ped_present"])
