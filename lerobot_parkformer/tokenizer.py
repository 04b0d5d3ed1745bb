"""Control tokenizer: continuous controls <-> the token sequence the ParkFormer decoder generates.

Vocabulary (built from :class:`gym_parking.action_bins.ActionBins`, so it follows the dataset's bins):
separate id ranges per axis, then three specials::

    [0, n_tb)                      throttle_brake bins
    [n_tb, n_tb + n_st)            steer bins
    [n_tb + n_st, ... + n_rev)     reverse bins
    BOS, EOS, PAD                  the last three ids

Sequence for T+1 future steps: ``[BOS, a_0, s_0, g_0, ..., a_T, s_T, g_T, EOS]`` (length 3 (T+1) + 2). The decoder
reads ``tokens[:, :-1]`` and is trained with cross-entropy on ``tokens[:, 1:]`` ignoring PAD. Steps that are
padding in the dataset (past the episode end, ``action_is_pad``) become PAD and carry no loss.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from gym_parking.action_bins import ActionBins


class ControlTokenizer(nn.Module):
    """Maps actions (B, S, 3) to token ids (B, 3 S + 2) and back. Bin values live in buffers (device-agnostic)."""

    def __init__(self, bins: ActionBins, n_steps: int) -> None:
        super().__init__()
        if n_steps < 1:
            raise ValueError(f"n_steps must be >= 1, got {n_steps}")
        self.bins = bins
        self.n_steps = n_steps
        self.sizes = bins.sizes
        self.offsets = (0, self.sizes[0], self.sizes[0] + self.sizes[1])
        n_ctrl = sum(self.sizes)
        self.bos_id, self.eos_id, self.pad_id = n_ctrl, n_ctrl + 1, n_ctrl + 2
        self.vocab_size = n_ctrl + 3
        self.seq_len = 3 * n_steps + 2
        for a, values in enumerate(bins.axis_values()):
            self.register_buffer(f"values_{a}", torch.tensor(values, dtype=torch.float32), persistent=False)
        # allowed[p, v]: id v may appear at target position p (position 0 is the token after BOS).
        allowed = torch.zeros(self.seq_len - 1, self.vocab_size, dtype=torch.bool)
        for p in range(self.seq_len - 1):
            lo, hi = self.id_range(p)
            allowed[p, lo:hi] = True
        self.register_buffer("allowed", allowed, persistent=False)

    def axis_values(self, axis: int) -> Tensor:
        """Bin values of axis 0 (throttle_brake), 1 (steer) or 2 (reverse): (n_bins,)."""
        return getattr(self, f"values_{axis}")

    def id_range(self, position: int) -> tuple[int, int]:
        """[lo, hi) of the ids valid at target ``position`` (0 = first control token, 3 S = EOS)."""
        if position == 3 * self.n_steps:
            return self.eos_id, self.eos_id + 1
        if not 0 <= position < 3 * self.n_steps:
            raise ValueError(f"position {position} outside [0, {3 * self.n_steps}]")
        axis = position % 3
        return self.offsets[axis], self.offsets[axis] + self.sizes[axis]

    def encode(self, actions: Tensor, is_pad: Tensor | None = None) -> Tensor:
        """actions (B, S, 3) in env units, is_pad (B, S) bool -> tokens (B, 3 S + 2) long.

        Each value maps to its nearest bin (exact for the dataset's snapped actions). ``S`` must equal
        ``n_steps``.
        """
        if actions.ndim != 3 or actions.shape[1:] != (self.n_steps, 3):
            raise ValueError(f"actions must be (B, {self.n_steps}, 3), got {tuple(actions.shape)}")
        b = actions.shape[0]
        ids = []
        for a in range(3):
            v = self.axis_values(a)
            idx = (actions[..., a : a + 1].float() - v).abs().argmin(dim=-1)  # (B, S)
            ids.append(idx + self.offsets[a])
        ctrl = torch.stack(ids, dim=-1)  # (B, S, 3)
        if is_pad is not None:
            ctrl = ctrl.masked_fill(is_pad.bool()[..., None], self.pad_id)
        ctrl = ctrl.reshape(b, 3 * self.n_steps)
        bos = torch.full((b, 1), self.bos_id, dtype=torch.long, device=actions.device)
        eos = torch.full((b, 1), self.eos_id, dtype=torch.long, device=actions.device)
        return torch.cat([bos, ctrl, eos], dim=1)

    def decode(self, ctrl_tokens: Tensor) -> Tensor:
        """Control tokens (B, 3 S') without BOS (any trailing EOS ignored) -> actions (B, S', 3) float.

        Ids outside an axis's range (only possible from an unconstrained decoder) are clamped into it.
        """
        n = (ctrl_tokens.shape[1] // 3) * 3
        toks = ctrl_tokens[:, :n].reshape(ctrl_tokens.shape[0], n // 3, 3)
        out = []
        for a in range(3):
            v = self.axis_values(a)
            idx = (toks[..., a] - self.offsets[a]).clamp(0, self.sizes[a] - 1)
            out.append(v[idx])
        return torch.stack(out, dim=-1)
