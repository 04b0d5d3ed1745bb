"""ControlTokenizer: actions <-> [BOS, (a, s, g) x T, EOS]."""

import numpy as np
import torch

from gym_parking.action_bins import DEFAULT_ACTION_BINS, ActionBins
from lerobot_parkformer.tokenizer import ControlTokenizer


def _snapped(n, steps, seed=0):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1, 1, size=(n, steps, 3))
    a[..., 2] = a[..., 2] > 0
    return torch.from_numpy(DEFAULT_ACTION_BINS.snap(a))


def test_round_trip_exact_on_snapped_actions():
    tok = ControlTokenizer(DEFAULT_ACTION_BINS, n_steps=4)
    a = _snapped(64, 4)
    ids = tok.encode(a)
    assert ids.shape == (64, 14) and ids.dtype == torch.long
    torch.testing.assert_close(tok.decode(ids[:, 1:-1]), a, rtol=0, atol=0)
    # Every bin of every axis survives the round trip.
    for axis, values in enumerate(DEFAULT_ACTION_BINS.axis_values()):
        full = torch.zeros(len(values), 4, 3)
        full[:, :, axis] = torch.tensor(values)[:, None]
        torch.testing.assert_close(tok.decode(tok.encode(full)[:, 1:-1]), full, rtol=0, atol=0)


def test_layout_vocabulary_and_padding():
    bins = DEFAULT_ACTION_BINS
    tok = ControlTokenizer(bins, n_steps=4)
    n_tb, n_st, n_rev = bins.sizes
    assert tok.vocab_size == n_tb + n_st + n_rev + 3
    assert (tok.bos_id, tok.eos_id, tok.pad_id) == (
        n_tb + n_st + n_rev,
        n_tb + n_st + n_rev + 1,
        tok.vocab_size - 1,
    )
    a = _snapped(3, 4)
    pad = torch.tensor([[False, False, True, True], [False] * 4, [False, True, True, True]])
    ids = tok.encode(a, pad)
    assert (ids[:, 0] == tok.bos_id).all() and (ids[:, -1] == tok.eos_id).all()
    ctrl = ids[:, 1:-1].reshape(3, 4, 3)
    assert (ctrl[pad] == tok.pad_id).all()
    real = ctrl[~pad]
    assert ((real[:, 0] >= 0) & (real[:, 0] < n_tb)).all()
    assert ((real[:, 1] >= n_tb) & (real[:, 1] < n_tb + n_st)).all()
    assert ((real[:, 2] >= n_tb + n_st) & (real[:, 2] < n_tb + n_st + n_rev)).all()
    # The allowed-id table follows the same layout (position 12 = EOS).
    assert tok.allowed.shape == (13, tok.vocab_size)
    assert tok.allowed[0, :n_tb].all() and not tok.allowed[0, n_tb:].any()
    assert tok.allowed[4, n_tb : n_tb + n_st].all() and tok.allowed[4].sum() == n_st
    assert tok.allowed[12, tok.eos_id] and tok.allowed[12].sum() == 1


def test_tokenizer_follows_custom_bins():
    bins = ActionBins(throttle_brake=(-1.0, 0.0, 0.5, 1.0), steer=(-1.0, 0.0, 1.0))
    tok = ControlTokenizer(bins, n_steps=2)
    assert tok.vocab_size == 4 + 3 + 2 + 3
    a = torch.tensor([[[0.45, 0.2, 1.0], [-0.9, -0.7, 0.0]]])
    out = tok.decode(tok.encode(a)[:, 1:-1])
    torch.testing.assert_close(out, torch.tensor([[[0.5, 0.0, 1.0], [-1.0, -1.0, 0.0]]]))
