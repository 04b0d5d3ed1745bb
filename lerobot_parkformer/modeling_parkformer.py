"""ParkFormer: transformer-based end-to-end parking with goal-conditioned BEV attention and pedestrian reasoning.

Data flow (B = batch, N = token_grid^2 BEV tokens, D = d_model + d_motion)::

    cameras (B, 4, 3, H, W) --backbone--> (B, 4, C, H/8, W/8) --LiftSplat--> BEV (B, C_lift, rows, cols)
      [perception="bev_gt": the recorded raster (B, 5, rows, cols) instead]
      [goal_fusion="concat": + a goal-square channel]
    BEV --BevEncoder--> tokens (B, N, d_model) + 2D sine-cosine encoding
      --GoalBevAttention(goal)--> goal-aware tokens (B, N, d_model)          [goal_fusion="cross_attention"]
      --average pool to fusion_token_grid--> (B, N_f, d_model)               [CPU default 16 -> 8]
    state, pedestrians --EgoPedestrianEncoder--> motion context (B, N_f, d_motion), predicted trajectories
    concat(features) + learnable positions --fusion TransformerEncoder--> memory (B, N_f, D)
    [BOS, a_0, s_0, g_0, ..., EOS] --ControlDecoder(memory)--> logits (B, 3 (T+1) + 1, vocab)

``ParkformerPolicy`` is the LeRobot policy around ``ParkformerModel``.
"""

from __future__ import annotations

import json
import logging
import math
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from lerobot.policies.pretrained import PreTrainedPolicy
from torch import Tensor, nn

from gym_parking.action_bins import ActionBins
from gym_parking.env import TASK_DESCRIPTIONS
from gym_parking.expert.controller import TrackerConfig, YieldConfig
from gym_parking.features import (
    ACTION,
    GOAL_DIM,
    NUM_BEV_CLASSES,
    OBS_BEV,
    OBS_DEPTH,
    OBS_GOAL,
    OBS_PEDESTRIANS,
    OBS_PEDESTRIANS_FUTURE,
    OBS_STATE,
    PED_FEATURES,
    STATE_NAMES,
)
from gym_parking.rig import BEV_CLASSES
from gym_parking.vehicle import VehicleParams

from .configuration_parkformer import ParkformerConfig
from .guard import FULL_BRAKE, arc_blocked, arc_hazards, guard_actions, guard_lookaheads, stopping_lengths
from .layers import MLP, ConvBNReLU, CrossAttentionBlock, sincos_1d, sincos_2d
from .lss import (
    IMAGE_STRIDE,
    BevEncoder,
    CompactBackbone,
    EfficientNetBackbone,
    LiftSplat,
    select_rig,
)
from .mirror import (
    mirror_batch,
    mirror_token_permutation,
    paired_batch,
    row_permutations,
    scenario_rows,
    where_rows,
)
from .pedestrian import PedestrianPredictor, trajectory_loss
from .tokenizer import ControlTokenizer

logger = logging.getLogger(__name__)

STEER_STATE_INDEX = STATE_NAMES.index("steer_angle")
"""Entry of ``observation.state`` holding the road wheel's angle (rad), read by ``steer_change_loss_weight``."""
GEAR_STATE_INDEX = STATE_NAMES.index("gear")
"""Entry of ``observation.state`` holding the engaged gear (0 forward, 1 reverse), read by
``steer_mean_in_forward=False``."""
MAX_STEER_RAD = VehicleParams().max_steer
"""Full lock (rad): a steer command of 1 turns the wheel to this angle (``gym_parking.vehicle``)."""
_CAR = VehicleParams()
"""The env's default car: its pedal limits scale ``obstacle_slow_speed``'s speed law."""
_SPEED_GAIN = TrackerConfig().speed_gain
"""The expert tracker's accelerator/brake gain, 1/s, which ``obstacle_slow_speed``'s law uses."""


# ---------------------------------------------------------------------------------------------------------------
# Goal encoder
# ---------------------------------------------------------------------------------------------------------------


def goal_features(goal: Tensor, scale_m: float) -> Tensor:
    """goal (B, 3) = (x, y, psi) -> (B, 4) = (x / s, y / s, cos psi, sin psi): geometry kept, yaw wrap-free."""
    return torch.stack(
        [goal[:, 0] / scale_m, goal[:, 1] / scale_m, torch.cos(goal[:, 2]), torch.sin(goal[:, 2])], dim=-1
    )


class GoalBevAttention(nn.Module):
    """Goal-conditioned cross-attention over the BEV tokens (paper III-C).

    tokens (B, N, d) (with positional encoding), goal (B, 3) -> goal-aware tokens (B, N, d),
    attention weights (B, heads, N).

    The goal MLP gives the query T_g; keys and values are the BEV tokens. One query per head yields an attention
    map over the BEV (what the paper visualizes) and a goal context vector. The goal-aware token i is
    ``LN(x_i + W_o ctx + T_g + W_a (N alpha_i))``: every token receives what the goal read from the scene and the
    goal itself, plus its own per-head goal relevance ``alpha_i`` (scaled by N to be O(1)), so the emphasis of the
    attention map is carried token by token into the fusion encoder. A feed-forward block follows.
    """

    def __init__(self, dim: int, n_heads: int, ff_dim: int, dropout: float, goal_scale_m: float) -> None:
        super().__init__()
        self.n_heads = n_heads
        self.goal_scale_m = goal_scale_m
        self.goal_mlp = MLP(4, dim, dim)
        self.q_proj = nn.Linear(dim, dim)
        self.kv_proj = nn.Linear(dim, 2 * dim)
        self.out_proj = nn.Linear(dim, dim)
        self.score_proj = nn.Linear(n_heads, dim)
        self.norm1 = nn.LayerNorm(dim)
        self.ff = nn.Sequential(nn.Linear(dim, ff_dim), nn.ReLU(inplace=True), nn.Linear(ff_dim, dim))
        self.norm2 = nn.LayerNorm(dim)
        self.dropout = nn.Dropout(dropout)

    def forward(self, tokens: Tensor, goal: Tensor) -> tuple[Tensor, Tensor]:
        b, n, d = tokens.shape
        h, dh = self.n_heads, d // self.n_heads
        t_g = self.goal_mlp(goal_features(goal, self.goal_scale_m))  # (B, d)
        q = self.q_proj(t_g).view(b, h, 1, dh)
        k, v = self.kv_proj(tokens).view(b, n, 2, h, dh).permute(2, 0, 3, 1, 4)  # (B, h, N, dh) each
        attn = torch.softmax((q @ k.transpose(-1, -2)) / math.sqrt(dh), dim=-1)  # (B, h, 1, N)
        ctx = self.out_proj((attn @ v).reshape(b, 1, d))  # (B, 1, d)
        scores = attn[:, :, 0].transpose(1, 2) * n  # (B, N, h)
        x = self.norm1(tokens + self.dropout(ctx + t_g[:, None]) + self.score_proj(scores))
        x = self.norm2(x + self.dropout(self.ff(x)))
        return x, attn[:, :, 0]


# ---------------------------------------------------------------------------------------------------------------
# Ego-pedestrian encoder
# ---------------------------------------------------------------------------------------------------------------


class EgoPedestrianEncoder(nn.Module):
    """Motion context from the ego state and the predicted pedestrian futures (paper III-D).

    state (B, S), pedestrians (B, K, H, 7), future (B, K, F, 3) or None ->
        motion tokens (B, n_tokens, d_motion), predicted positions (B, K, F, 2) or None, present (B, K) or None.

    Ego (the ``ego_state_indices`` of the normalized state) -> MLP -> one embedding, broadcast to ``n_tokens``
    tokens with a 1D sine-cosine encoding (so that each BEV token gets its own ego query). With pedestrians,
    ``n_motion_layers`` cross-attention blocks use these ego tokens as queries and the predicted pedestrian
    embeddings (+ a projection of the predicted position + a sine-cosine encoding of the future step) as keys and
    values. A learned "no pedestrian" key is always present so a scene without pedestrians attends to it instead
    of to nothing. ``use_pedestrians=False`` skips the predictor and the attention entirely.
    """

    def __init__(self, config: ParkformerConfig, n_tokens: int) -> None:
        super().__init__()
        d = config.d_motion
        self.state_index = list(config.ego_state_indices)
        # Positions (within the selected entries) that are fed as 0, the normalized dataset mean.
        self.knockout = [self.state_index.index(i) for i in config.ego_state_knockout]
        # Training-only Gaussian noise per selected entry (normalized units); a buffer so it follows .to(device).
        noise = list(config.ego_state_noise_std) or [0.0] * len(self.state_index)
        self.register_buffer("ego_noise_std", torch.tensor(noise, dtype=torch.float32), persistent=False)
        self.use_noise = any(v > 0 for v in noise)
        self.use_pedestrians = config.use_pedestrians
        self.ego_mlp = MLP(len(self.state_index), d, d)
        self.register_buffer("ego_pe", sincos_1d(n_tokens, d), persistent=False)
        self.ego_norm = nn.LayerNorm(d)
        if self.use_pedestrians:
            self.predictor = PedestrianPredictor(
                hidden_dim=config.ped_hidden,
                out_dim=d,
                future_steps=config.ped_future_steps,
                pos_scale=config.ped_pos_scale,
                vel_scale=config.ped_vel_scale,
                acc_scale=config.ped_acc_scale,
                teacher_forcing=config.ped_teacher_forcing,
            )
            self.pos_scale = config.ped_pos_scale
            self.pos_embed = nn.Linear(2, d)
            self.register_buffer("ped_pe", sincos_1d(config.ped_future_steps, d), persistent=False)
            self.null_kv = nn.Parameter(torch.randn(1, 1, d) * 0.02)
            self.blocks = nn.ModuleList(
                [
                    CrossAttentionBlock(d, config.n_motion_heads, 2 * d, config.dropout)
                    for _ in range(config.n_motion_layers)
                ]
            )

    def forward(
        self, state: Tensor, pedestrians: Tensor | None, future: Tensor | None = None
    ) -> tuple[Tensor, Tensor | None, Tensor | None]:
        ego_in = state[:, self.state_index]  # (B, S)
        if self.knockout:
            ego_in = ego_in.clone()
            ego_in[:, self.knockout] = 0.0
        if self.training and self.use_noise:
            ego_in = ego_in + torch.randn_like(ego_in) * self.ego_noise_std
        ego = self.ego_mlp(ego_in)  # (B, d)
        x = self.ego_norm(ego[:, None] + self.ego_pe)  # (B, n_tokens, d)
        if not self.use_pedestrians:
            return x, None, None
        b, k = pedestrians.shape[:2]
        pred, emb = self.predictor(pedestrians, future)  # (B, K, F, 2), (B, K, F, d)
        kv = emb + self.pos_embed(pred / self.pos_scale) + self.ped_pe
        kv = torch.cat([self.null_kv.expand(b, 1, -1), kv.reshape(b, -1, kv.shape[-1])], dim=1)
        present = pedestrians[:, :, -1, PED_FEATURES - 1] > 0.5  # (B, K) exists now
        absent = (~present)[:, :, None].expand(b, k, pred.shape[2]).reshape(b, -1)
        key_padding = torch.cat([absent.new_zeros(b, 1), absent], dim=1)  # the null key is never masked
        for block in self.blocks:
            x = block(x, kv, key_padding_mask=key_padding)
        return x, pred, present


# ---------------------------------------------------------------------------------------------------------------
# Control decoder with incremental (KV-cached) decoding
# ---------------------------------------------------------------------------------------------------------------


class DecoderLayer(nn.Module):
    """Pre-norm transformer decoder layer whose self-attention can run incrementally.

    x (B, L, D), memory keys/values (B, h, N, dh) each, cache (keys, values) of earlier positions or None ->
    (B, L, D), updated cache. Without a cache the self-attention is causal over the L positions.
    """

    def __init__(self, dim: int, n_heads: int, ff_dim: int, dropout: float) -> None:
        super().__init__()
        self.n_heads = n_heads
        self.dropout_p = dropout
        self.norm1 = nn.LayerNorm(dim)
        self.qkv = nn.Linear(dim, 3 * dim)
        self.sa_out = nn.Linear(dim, dim)
        self.norm2 = nn.LayerNorm(dim)
        self.q_ca = nn.Linear(dim, dim)
        self.kv_ca = nn.Linear(dim, 2 * dim)
        self.ca_out = nn.Linear(dim, dim)
        self.norm3 = nn.LayerNorm(dim)
        self.ff = nn.Sequential(
            nn.Linear(dim, ff_dim), nn.ReLU(inplace=True), nn.Dropout(dropout), nn.Linear(ff_dim, dim)
        )
        self.dropout = nn.Dropout(dropout)

    def _heads(self, x: Tensor) -> Tensor:
        b, n, d = x.shape
        return x.view(b, n, self.n_heads, d // self.n_heads).transpose(1, 2)

    def memory_kv(self, memory: Tensor) -> tuple[Tensor, Tensor]:
        """memory (B, N, D) -> cross-attention keys and values (B, h, N, dh), computed once per sequence."""
        k, v = self.kv_ca(memory).chunk(2, dim=-1)
        return self._heads(k), self._heads(v)

    def forward(
        self, x: Tensor, mem_kv: tuple[Tensor, Tensor], cache: tuple[Tensor, Tensor] | None = None
    ) -> tuple[Tensor, tuple[Tensor, Tensor]]:
        b, seq, d = x.shape
        p = self.dropout_p if self.training else 0.0
        q, k, v = (self._heads(t) for t in self.qkv(self.norm1(x)).chunk(3, dim=-1))
        if cache is not None:
            k = torch.cat([cache[0], k], dim=2)
            v = torch.cat([cache[1], v], dim=2)
        # With a cache the new positions come last, so they may see everything cached (no mask needed for L = 1).
        causal = cache is None and seq > 1
        sa = F.scaled_dot_product_attention(q, k, v, dropout_p=p, is_causal=causal)
        x = x + self.dropout(self.sa_out(sa.transpose(1, 2).reshape(b, seq, d)))
        qc = self._heads(self.q_ca(self.norm2(x)))
        ca = F.scaled_dot_product_attention(qc, mem_kv[0], mem_kv[1], dropout_p=p)
        x = x + self.dropout(self.ca_out(ca.transpose(1, 2).reshape(b, seq, d)))
        x = x + self.dropout(self.ff(self.norm3(x)))
        return x, (k, v)


class ControlDecoder(nn.Module):
    """Autoregressive control-token decoder (paper III-E).

    Teacher-forced: tokens (B, L), memory (B, N, D) -> logits (B, L, vocab).
    Generation: memory -> tokens (B, n) with a KV cache: each step runs one position through the layers, so the
    cost is linear in the sequence length; the memory's cross-attention keys/values are computed once.
    """

    def __init__(
        self,
        vocab_size: int,
        max_len: int,
        dim: int,
        n_heads: int,
        ff_dim: int,
        n_layers: int,
        dropout: float,
    ) -> None:
        super().__init__()
        self.tok_emb = nn.Embedding(vocab_size, dim)
        # The paper supplements the transformer with sinusoidal positional encodings.
        self.register_buffer("pos", sincos_1d(max_len, dim), persistent=False)
        self.layers = nn.ModuleList([DecoderLayer(dim, n_heads, ff_dim, dropout) for _ in range(n_layers)])
        self.norm = nn.LayerNorm(dim)
        self.head = nn.Linear(dim, vocab_size)
        self.emb_dropout = nn.Dropout(dropout)

    def forward(self, tokens: Tensor, memory: Tensor) -> Tensor:
        x = self.emb_dropout(self.tok_emb(tokens) + self.pos[: tokens.shape[1]])
        for layer in self.layers:
            x, _ = layer(x, layer.memory_kv(memory))
        return self.head(self.norm(x))

    @torch.no_grad()
    def generate(
        self,
        memory: Tensor,
        bos_id: int,
        allowed: Tensor,
        n_tokens: int,
        sample: bool = False,
        temperature: float = 1.0,
        generator: torch.Generator | None = None,
        go_ids: Tensor | None = None,
        sample_first: Tensor | None = None,
        go_first: Tensor | None = None,
        go_first_ids: Tensor | None = None,
        mirror_perm: Tensor | None = None,
        steer_values: Tensor | None = None,
        steer_offset: int = 0,
        steer_window: float | None = None,
        steer_lock_snap: float | None = None,
        steer_mean_rows: Tensor | None = None,
        members: list[tuple[ControlDecoder, Tensor]] | None = None,
        pedal_values: Tensor | None = None,
        pedal_mean_rows: Tensor | None = None,
        pedal_mean_throttle_only: bool = False,
    ) -> Tensor:
        """memory (B, N, D), allowed (>= n_tokens, vocab) bool ids per position -> tokens (B, n_tokens).

        ``members`` (``ensemble_paths``): further (decoder, memory) pairs, each memory shaped as ``memory``. Each
        step's distribution is then the mean of this decoder's and every member's (their log-probabilities mixed
        as log-mean-exp), the chosen token is fed back to all of them, and every option below applies to that
        mixture. None or empty: this decoder alone, unchanged.

        ``steer_values`` (n_steer,) float with ``steer_offset`` (the id of its first bin), greedy only
        (``decoding="steer_mean"``): at every steer position (1, 4, 7, ...) the token is the bin nearest the
        distribution's expected steer instead of its arg-max; pedal and reverse stay arg-max. The expected value
        of a mirror-symmetric distribution is 0, whatever the bins' tie-break; its arg-max need not be. With
        ``steer_window`` (fraction of full lock) the mean is taken over the bins within that distance of the
        arg-max bin only: the mean of a two-peaked distribution (keep this lock or swing to the other) lies between
        the peaks, a steer neither choice asks for; the windowed mean stays in the arg-max's peak. With
        ``steer_lock_snap`` (fraction of full lock) a row whose arg-max is a full-lock bin (the first or last steer
        bin) and whose mean lies on that side at least this far takes the lock: the bins end there, so the mean of
        a distribution peaked at the lock always falls short of it.
        ``steer_mean_rows`` (B,) bool: the rows decoded so; the others' steer is the arg-max (None: every row).

        ``pedal_values`` (n_pedal,) float with ``pedal_mean_rows`` (B,) bool, greedy or steer mean only
        (``pedal_mean_moving``; the pedal bins start at id 0): at every pedal position (0, 3, 6, ...) those rows'
        token is the bin nearest the distribution's expected pedal; the other rows' pedal stays the arg-max. With
        ``pedal_mean_throttle_only`` the mean's bin is taken only where the arg-max is a throttle and the mean's bin
        lies below it (a throttle may shrink, a brake is never softened).

        ``mirror_perm`` (B, vocab) long (``mirror_ensemble``): the memory is (2B, N, D), the observations followed
        by their mirror images (:func:`~lerobot_parkformer.mirror.paired_batch`), and the result is (B, n_tokens).
        Each token is chosen from the mixture (mean) of the two rows' distributions, the second row's read through
        its row of the permutation (steer bins reversed; the identity where a sample is paired with itself), and
        fed back to the second row permuted; every other option below then applies to the mixture.

        ``go_first`` (B,) bool with ``go_first_ids`` (vocab,) bool: rows whose first token (the next pedal) is the
        arg-max among ``go_first_ids`` (the throttle bins: the pedestrian guard's resume); the later tokens of those
        rows are decoded after it as usual.

        ``sample_first`` (B,) bool, greedy only: rows whose first token (the next pedal) is sampled from its
        softmax with ``temperature``; every other token of every row is the arg-max.

        ``go_ids`` (vocab,) bool, greedy only: at every pedal position (0, 3, 6, ...) first choose between pulling
        (the ``go_ids``) and braking/coasting (the other pedal ids) by their summed probability, then the arg-max
        id inside the chosen group. Plain arg-max over the bins favours the full-brake bin, which holds its mass in
        one id, over a throttle whose mass is spread over several bins.
        """
        if mirror_perm is not None and memory.shape[0] % 2:
            raise ValueError(f"mirror_perm needs a memory of 2B rows, got {memory.shape[0]}")
        b = memory.shape[0] // 2 if mirror_perm is not None else memory.shape[0]
        nets = [(self, memory), *(members or [])]
        for _, mem in nets[1:]:
            if mem.shape[0] != memory.shape[0]:
                raise ValueError(f"members: every memory needs {memory.shape[0]} rows, got {mem.shape[0]}")
        mem_kvs = [[layer.memory_kv(mem) for layer in net.layers] for net, mem in nets]
        caches: list[list[tuple[Tensor, Tensor] | None]] = [[None] * len(net.layers) for net, _ in nets]
        tok_in = torch.full((memory.shape[0],), bos_id, dtype=torch.long, device=memory.device)
        out = []
        for s in range(n_tokens):
            net_logits = []
            for j, (net, _) in enumerate(nets):
                x = (net.tok_emb(tok_in) + net.pos[s])[:, None]
                for i, layer in enumerate(net.layers):
                    x, caches[j][i] = layer(x, mem_kvs[j][i], caches[j][i])
                net_logits.append(net.head(net.norm(x[:, 0])).masked_fill(~allowed[s], float("-inf")))
            if len(nets) == 1:
                logits = net_logits[0]
            else:
                # log of the mean of the networks' distributions (rows, vocab)
                logp = torch.stack([torch.log_softmax(lg, dim=-1) for lg in net_logits])
                logits = torch.logsumexp(logp, dim=0) - math.log(len(nets))
            if mirror_perm is not None:
                # log of the mean of the two distributions, in the observation's frame (B, vocab)
                logp = torch.log_softmax(logits, dim=-1)
                logits = torch.logaddexp(logp[:b], logp[b:].gather(1, mirror_perm)) - math.log(2.0)
            if sample:
                probs = torch.softmax(logits / temperature, dim=-1)
                tok = torch.multinomial(probs, 1, generator=generator)[:, 0]
            elif go_ids is not None and s % 3 == 0:
                go = (torch.softmax(logits, dim=-1) * go_ids).sum(dim=-1) > 0.5
                tok_go = logits.masked_fill(~go_ids, float("-inf")).argmax(dim=-1)
                tok_stop = logits.masked_fill(go_ids, float("-inf")).argmax(dim=-1)
                tok = torch.where(go, tok_go, tok_stop)
            elif pedal_values is not None and s % 3 == 0:
                probs = torch.softmax(logits[:, : pedal_values.shape[0]], dim=-1)
                mean = probs @ pedal_values  # (B,) expected pedal, -1 (full brake) to 1 (full throttle)
                tok = (mean[:, None] - pedal_values).abs().argmin(dim=-1)
                greedy_tok = logits.argmax(dim=-1)
                use = (
                    pedal_mean_rows.to(tok.device)
                    if pedal_mean_rows is not None
                    else torch.ones_like(tok, dtype=torch.bool)
                )
                if pedal_mean_throttle_only:
                    use = (
                        use & (pedal_values[greedy_tok] > 0) & (pedal_values[tok] < pedal_values[greedy_tok])
                    )
                tok = torch.where(use, tok, greedy_tok)
            elif steer_values is not None and s % 3 == 1:
                n_st = steer_values.shape[0]
                steer_logits = logits[:, steer_offset : steer_offset + n_st]
                if steer_window is not None:
                    peak = steer_values[steer_logits.argmax(dim=-1)]  # (B,)
                    far = (steer_values - peak[:, None]).abs() > steer_window  # (B, n_steer)
                    steer_logits = steer_logits.masked_fill(far, float("-inf"))
                probs = torch.softmax(steer_logits, dim=-1)
                mean = probs @ steer_values  # (B,) expected steer, fraction of full lock
                tok = (mean[:, None] - steer_values).abs().argmin(dim=-1) + steer_offset
                if steer_lock_snap is not None:
                    arg = steer_logits.argmax(dim=-1)  # (B,) the window keeps the arg-max bin
                    at_lock = (arg == 0) | (arg == n_st - 1)
                    snap = at_lock & (mean * steer_values[arg] >= steer_lock_snap)
                    tok = torch.where(snap, arg + steer_offset, tok)
                if steer_mean_rows is not None:
                    tok = torch.where(steer_mean_rows.to(tok.device), tok, logits.argmax(dim=-1))
            else:
                tok = logits.argmax(dim=-1)
                if sample_first is not None and s == 0 and sample_first.any():
                    probs = torch.softmax(logits / temperature, dim=-1)
                    drawn = torch.multinomial(probs, 1, generator=generator)[:, 0]
                    tok = torch.where(sample_first.to(tok.device), drawn, tok)
            if go_first is not None and s == 0 and go_first.any():
                forced = logits.masked_fill(~go_first_ids, float("-inf")).argmax(dim=-1)
                tok = torch.where(go_first.to(tok.device), forced, tok)
            out.append(tok)
            tok_in = (
                tok if mirror_perm is None else torch.cat([tok, mirror_perm.gather(1, tok[:, None])[:, 0]])
            )
        return torch.stack(out, dim=1)


# ---------------------------------------------------------------------------------------------------------------
# The whole network
# ---------------------------------------------------------------------------------------------------------------


def _widen_for_goal_channel(module: nn.Module, state_dict: dict, prefix: str, *args: Any) -> None:
    """Load-state-dict pre-hook of a ``goal_fusion="concat"`` BEV encoder: a first-conv weight with one input
    channel fewer (a cross-attention checkpoint's, whose BEV has no goal channel) gets a zero weight for the goal
    channel, so the encoder starts out computing what the checkpoint's did and the fine-tune learns the goal
    channel's weights (the "target concat" removal fine-tune of ``docs/benchmark.md``, session 8). Any other
    mismatch is left for ``load_state_dict`` to report.
    """
    key = f"{prefix}net.0.0.weight"  # BevEncoder.net[0] is ConvBNReLU, whose [0] is the Conv2d
    weight = state_dict.get(key)
    expected = module.net[0][0].weight.shape  # (c_out, c_in, k, k)
    if weight is not None and weight.ndim == 4 and weight.shape[1] == expected[1] - 1:
        pad = weight.new_zeros(weight.shape[0], 1, *weight.shape[2:])
        state_dict[key] = torch.cat([weight, pad], dim=1)
        logger.info("Target concat: the checkpoint's BEV encoder gets a zero-initialised goal channel")


class ParkformerModel(nn.Module):
    """Perception + goal + motion + fusion encoder + control decoder (see the module docstring for shapes)."""

    def __init__(self, config: ParkformerConfig) -> None:
        super().__init__()
        self.config = config
        spec = config.bev_spec
        self.bev_shape = spec.shape
        self.n_tokens = config.fusion_token_grid**2
        dim = config.d_model + config.d_motion

        if config.perception == "cameras":
            if config.backbone == "compact":
                self.backbone: nn.Module = CompactBackbone(config.backbone_channels, config.backbone_blocks)
            else:
                self.backbone = EfficientNetBackbone(config.backbone, config.backbone_weights_path)
            self.lss = LiftSplat(
                in_channels=self.backbone.out_channels,
                out_channels=config.lift_channels,
                rig=select_rig(config.camera_names),
                image_size=config.image_size,
                bev=spec,
                depth_bins=config.depth_bins,
                depth_range=(config.depth_min, config.depth_max),
                z_range=(config.lift_z_min, config.lift_z_max),
            )
            bev_in = config.lift_channels
            if config.bev_seg_loss_weight > 0:
                self.seg_head = nn.Sequential(
                    ConvBNReLU(bev_in, bev_in), nn.Conv2d(bev_in, NUM_BEV_CLASSES, kernel_size=1)
                )
                self.register_buffer(
                    "seg_pos_weight",
                    torch.tensor(config.bev_seg_pos_weight, dtype=torch.float32).view(1, -1, 1, 1),
                    persistent=False,
                )
        else:
            bev_in = NUM_BEV_CLASSES
        if config.goal_fusion == "concat":
            bev_in += 1
            xs, ys = spec.cell_centres()
            self.register_buffer("cell_x", torch.tensor(xs, dtype=torch.float32), persistent=False)
            self.register_buffer("cell_y", torch.tensor(ys, dtype=torch.float32), persistent=False)

        self.bev_encoder = BevEncoder(bev_in, config.bev_channels, config.d_model, config.token_grid)
        if config.goal_fusion == "concat":
            self.bev_encoder.register_load_state_dict_pre_hook(_widen_for_goal_channel)
        self.register_buffer(
            "bev_pe", sincos_2d(config.token_grid, config.token_grid, config.d_model), persistent=False
        )
        if config.goal_fusion == "cross_attention":
            self.goal_attn = GoalBevAttention(
                config.d_model, config.n_heads, config.dim_feedforward, config.dropout, config.goal_scale_m
            )
        self.motion = EgoPedestrianEncoder(config, self.n_tokens)
        if config.arc_hazard_input:
            # Zero-initialised: a checkpoint without this input (its key missing on loading) starts out computing
            # exactly what it did, and the fine-tune learns what the hazard bits are worth.
            self.hazard_embed = nn.Linear(2, config.d_motion, bias=False)
            nn.init.zeros_(self.hazard_embed.weight)
        self.fuse_pos = nn.Parameter(torch.randn(self.n_tokens, dim) * 0.02)
        layer = nn.TransformerEncoderLayer(
            dim, config.n_heads, config.dim_feedforward, config.dropout, batch_first=True, norm_first=True
        )
        self.encoder = nn.TransformerEncoder(
            layer, config.n_encoder_layers, norm=nn.LayerNorm(dim), enable_nested_tensor=False
        )
        self.tokenizer = ControlTokenizer(config.action_bins, config.n_future_steps)
        # Ids of the throttle bins (> 0) of the pedal axis, for decoding="pedal_mass".
        go_ids = torch.zeros(self.tokenizer.vocab_size, dtype=torch.bool)
        lo, hi = self.tokenizer.id_range(0)
        go_ids[lo:hi] = self.tokenizer.axis_values(0) > 0
        self.register_buffer("go_ids", go_ids, persistent=False)
        self.decoder = ControlDecoder(
            self.tokenizer.vocab_size,
            self.tokenizer.seq_len,
            dim,
            config.n_heads,
            config.dim_feedforward,
            config.n_decoder_layers,
            config.dropout,
        )

    # --- perception --------------------------------------------------------------------------------------
    def camera_bev(self, batch: dict[str, Tensor]) -> tuple[Tensor, Tensor]:
        """Cameras -> BEV features (B, C_lift, rows, cols), depth logits (B, N_cam, D, h, w)."""
        images = torch.stack([batch[k] for k in self.config.camera_keys], dim=1)  # (B, N, 3, H, W)
        b, n = images.shape[:2]
        feats = self.backbone(images.flatten(0, 1))
        feats = feats.view(b, n, *feats.shape[1:])
        return self.lss(feats)

    def resample_bev(self, raster: Tensor) -> Tensor:
        """GT raster (B, 5, r, c) {0, 1}, or its bit-packed form (B, r, c) (bit k = class k, as recorded), over the
        same extent -> (B, 5, rows, cols) float in {0, 1}.

        Coarser target grids take the max over each block (an object that touches a cell occupies it).
        """
        if raster.ndim == 3:
            bits = torch.arange(NUM_BEV_CLASSES, device=raster.device)
            raster = (raster.long()[:, None] >> bits[None, :, None, None]) & 1
        raster = raster.float()
        if tuple(raster.shape[-2:]) == self.bev_shape:
            return raster
        if raster.shape[-2] >= self.bev_shape[0] and raster.shape[-1] >= self.bev_shape[1]:
            return F.adaptive_max_pool2d(raster, self.bev_shape)
        return F.interpolate(raster, size=self.bev_shape, mode="nearest")

    def goal_raster(self, goal: Tensor) -> Tensor:
        """goal (B, 3) -> (B, 1, rows, cols): E2E Parking's target channel, a square of side goal_square_m."""
        half = self.config.goal_square_m / 2.0
        res = self.config.bev_resolution
        dx = (self.cell_x[None, :] - goal[:, :1]).abs()  # (B, rows)
        dy = (self.cell_y[None, :] - goal[:, 1:2]).abs()  # (B, cols)
        # The cell holding the goal is always set, so a grid coarser than the square still shows the target.
        in_x = (dx <= half) | (dx <= res / 2)
        in_y = (dy <= half) | (dy <= res / 2)
        return (in_x[:, :, None] & in_y[:, None, :]).float()[:, None]

    # --- encoder -----------------------------------------------------------------------------------------
    def encode(
        self, batch: dict[str, Tensor], with_future: bool = False, arc_hazard: Tensor | None = None
    ) -> tuple[Tensor, dict[str, Any]]:
        """Batch -> memory (B, N, D) and intermediate outputs (depth logits, BEV, attention, pedestrians).

        ``arc_hazard`` (B, 2) {0, 1}: the arc test for the forward and the reverse gear, required with
        ``arc_hazard_input`` (:meth:`ParkformerPolicy.arc_hazard` computes it from the raw observation).
        """
        cfg = self.config
        if cfg.arc_hazard_input and arc_hazard is None:
            raise ValueError(
                "arc_hazard_input=True: encode needs arc_hazard (B, 2); call ParkformerPolicy.encode, which "
                "computes it from the batch"
            )
        aux: dict[str, Any] = {}
        if cfg.perception == "cameras":
            bev, aux["depth_logits"] = self.camera_bev(batch)
            aux["bev_features"] = bev
        else:
            bev = self.resample_bev(batch[OBS_BEV])
        goal = batch[OBS_GOAL].float()
        if cfg.goal_fusion == "concat":
            bev = torch.cat([bev, self.goal_raster(goal)], dim=1)
        tokens = self.bev_encoder(bev).flatten(2).transpose(1, 2) + self.bev_pe  # (B, N, d_model)
        if cfg.goal_fusion == "cross_attention":
            tokens, aux["goal_attention"] = self.goal_attn(tokens, goal)
        if cfg.fusion_token_grid != cfg.token_grid:
            g = cfg.token_grid
            grid = tokens.transpose(1, 2).reshape(tokens.shape[0], -1, g, g)
            tokens = F.adaptive_avg_pool2d(grid, cfg.fusion_token_grid).flatten(2).transpose(1, 2)
        future = batch.get(OBS_PEDESTRIANS_FUTURE) if with_future else None
        motion, aux["ped_pred"], aux["ped_present"] = self.motion(
            batch[OBS_STATE].float(), batch.get(OBS_PEDESTRIANS), future
        )
        if cfg.arc_hazard_input:
            if tuple(arc_hazard.shape) != (tokens.shape[0], 2):
                raise ValueError(
                    f"arc_hazard must be (B, 2) = ({tokens.shape[0]}, 2), got {tuple(arc_hazard.shape)}"
                )
            motion = motion + self.hazard_embed(arc_hazard.to(motion.dtype))[:, None]
        fused = torch.cat([tokens, motion.expand(tokens.shape[0], self.n_tokens, -1)], dim=-1) + self.fuse_pos
        return self.encoder(fused), aux

    # --- decoding ----------------------------------------------------------------------------------------
    def generate(
        self,
        memory: Tensor,
        n_steps: int,
        generator: torch.Generator | None = None,
        sample_first: Tensor | None = None,
        go_first: Tensor | None = None,
        mirror_rows: Tensor | None = None,
        steer_mean_rows: Tensor | None = None,
        members: list[tuple[ParkformerModel, Tensor]] | None = None,
        pedal_mean_rows: Tensor | None = None,
    ) -> Tensor:
        """memory -> actions (B, n_steps, 3) in env units, decoding only the 3 n_steps control tokens needed.

        ``sample_first`` (B,) bool: rows whose first pedal is sampled (``decoding="sample_standing"``).
        ``go_first`` (B,) bool: rows whose first pedal is the arg-max throttle bin (the guard's resume).
        ``mirror_rows`` (B,) bool (``mirror_ensemble``): the memory is (2B, N, D), the batch followed by the mirror
        image of these rows and by the other rows themselves; each token comes from the mixture of the two
        (:meth:`ControlDecoder.generate`).
        ``steer_mean_rows`` (B,) bool (``decoding="steer_mean"``): the rows whose steer is the mean; None: all.
        ``pedal_mean_rows`` (B,) bool (``pedal_mean_moving``): the rows whose pedal is the mean; None: none.
        ``members`` (``ensemble_paths``): further (network, memory) pairs decoded with this one, each token from the
        mean of their distributions (:meth:`ControlDecoder.generate`); their vocabulary must be this one's.
        """
        tok = self.tokenizer
        ids = self.decoder.generate(
            memory,
            tok.bos_id,
            tok.allowed,
            3 * n_steps,
            sample=self.config.decoding == "sample",
            temperature=self.config.temperature,
            generator=generator,
            go_ids=self.go_ids if self.config.decoding == "pedal_mass" else None,
            sample_first=sample_first,
            go_first=go_first,
            go_first_ids=self.go_ids,
            mirror_perm=None
            if mirror_rows is None
            else row_permutations(self._mirror_perm(memory.device), mirror_rows),
            steer_values=tok.axis_values(1) if self.config.decoding == "steer_mean" else None,
            steer_offset=tok.id_range(1)[0],
            steer_window=self.config.steer_mean_window,
            steer_lock_snap=self.config.steer_mean_lock_snap,
            steer_mean_rows=steer_mean_rows,
            members=[(net.decoder, mem) for net, mem in members or []],
            pedal_values=None if pedal_mean_rows is None else tok.axis_values(0),
            pedal_mean_rows=pedal_mean_rows,
            pedal_mean_throttle_only=self.config.pedal_mean_throttle_only,
        )
        return tok.decode(ids)

    def _mirror_perm(self, device: torch.device) -> Tensor:
        """:func:`~lerobot_parkformer.mirror.mirror_token_permutation` of the tokenizer, computed once (the
        vocabulary is fixed at construction), on ``device``."""
        if getattr(self, "_mirror_perm_cache", None) is None:
            self._mirror_perm_cache = mirror_token_permutation(self.tokenizer)
        return self._mirror_perm_cache.to(device)

    @torch.no_grad()
    def first_pedal_distribution(self, memory: Tensor) -> Tensor:
        """memory (B, N, D) -> (B, n_throttle_brake) probabilities of the first control token (the next pedal).

        Greedy decoding takes the arg-max of this distribution; the probes read how sure the network is (for
        example of braking while the expert would pull away).
        """
        tok = self.tokenizer
        bos = torch.full((memory.shape[0], 1), tok.bos_id, dtype=torch.long, device=memory.device)
        logits = self.decoder(bos, memory)[:, 0]
        lo, hi = tok.id_range(0)
        return torch.softmax(logits[:, lo:hi], dim=-1)

    # --- losses ------------------------------------------------------------------------------------------
    def depth_loss(self, depth_logits: Tensor, depth: Tensor) -> Tensor:
        """CE of depth logits (B, N, D, h, w) against metric depth (B, N, h', w') (0 = no hit, ignored)."""
        cfg = self.config
        b, n, d, h, w = depth_logits.shape
        depth = depth.float()
        if tuple(depth.shape[-2:]) != (h, w):
            # Nearest surface over each block: min-pool, with "no hit" (0) treated as infinitely far.
            far = torch.where(depth > 0, depth, torch.full_like(depth, float("inf")))
            far = -F.adaptive_max_pool2d(-far, (h, w))
            depth = torch.where(torch.isfinite(far), far, torch.zeros_like(far))
        step = (cfg.depth_max - cfg.depth_min) / cfg.depth_bins
        target = torch.floor((depth - cfg.depth_min) / step).long()
        valid = (depth >= cfg.depth_min) & (depth < cfg.depth_max)
        target = torch.where(valid, target, torch.full_like(target, -100))
        logits = depth_logits.permute(0, 1, 3, 4, 2).reshape(-1, d)
        if not valid.any():
            return logits.sum() * 0.0
        return F.cross_entropy(logits, target.reshape(-1), ignore_index=-100)

    def seg_loss(self, bev_features: Tensor, raster: Tensor) -> Tensor:
        """Multi-label BCE of the BEV-segmentation head against the GT raster resampled to the grid."""
        logits = self.seg_head(bev_features)
        target = self.resample_bev(raster)
        return F.binary_cross_entropy_with_logits(logits, target, pos_weight=self.seg_pos_weight)


# ---------------------------------------------------------------------------------------------------------------
# LeRobot policy
# ---------------------------------------------------------------------------------------------------------------


def saved_state_stats(checkpoint: Path) -> tuple[Tensor, Tensor]:
    """(mean, std), (S,) each, of ``observation.state`` from a checkpoint folder's saved preprocessor (the
    normalizer step's state file that ``lerobot-train`` writes next to ``model.safetensors``)."""
    from safetensors.torch import load_file

    spec = checkpoint / "policy_preprocessor.json"
    if not spec.is_file():
        raise ValueError(
            f"{checkpoint} has no policy_preprocessor.json: the raw observation.state statistics that the "
            'options reading raw state entries (decoding="sample_standing", steer_mean_when_standing=False, '
            "steer_mean_in_forward=False, the pedestrian guard, arc_hazard_input, the mirror ensemble, the "
            "obstacle brake, the park hold) need come from a local checkpoint folder "
            "written by lerobot-train"
        )
    steps = json.loads(spec.read_text()).get("steps", [])
    files = [st["state_file"] for st in steps if st.get("registry_name") == "normalizer_processor"]
    if not files:
        raise ValueError(f"{spec} has no normalizer_processor step with a state file")
    stats = load_file(str(checkpoint / files[0]))
    keys = (f"{OBS_STATE}.mean", f"{OBS_STATE}.std")
    if not all(k in stats for k in keys):
        raise ValueError(f"{checkpoint / files[0]} lacks {keys[0]} / {keys[1]}")
    return tuple(stats[k].flatten().float() for k in keys)  # type: ignore[return-value]


def _goal_distance(batch: dict[str, Tensor]) -> Tensor:
    """(B,) metres from the ego centre to the slot centre (the ``observation.goal`` input, the slot in the ego
    frame): what the guard's resume, the speed limit and the park hold bound by a radius."""
    return torch.linalg.vector_norm(batch[OBS_GOAL][:, :2].float(), dim=-1)


class ParkformerPolicy(PreTrainedPolicy):
    """ParkFormer as a LeRobot policy.

    ``forward(batch)`` -> (loss, metrics) for training; ``select_action(batch)`` -> (B, 3) controls in env units
    ([throttle_brake, steer, reverse]); ``predict_action_chunk(batch)`` -> (B, n_future_steps, 3);
    ``explain(batch)`` -> goal attention over the BEV and predicted pedestrian trajectories.
    """

    config_class = ParkformerConfig
    name = "parkformer"

    def __init__(
        self,
        config: ParkformerConfig,
        dataset_stats: dict[str, dict[str, Tensor]] | None = None,
        dataset_meta: Any | None = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(config)
        config.validate_features()
        if dataset_meta is not None and config.action_bins_from_dataset:
            self._read_dataset_bins(dataset_meta)
        # The raw state's mean and std (S,) each, to read raw speeds and wheel angles for the loss weights (the
        # batch's state is normalized); lerobot-train passes the dataset's stats, except when it resumes a run.
        self._state_stats: tuple[Tensor, Tensor] | None = None
        state_stats = (dataset_stats or {}).get(OBS_STATE)
        if state_stats is not None and "mean" in state_stats and "std" in state_stats:
            mean, std = (torch.as_tensor(state_stats[k]).flatten().float() for k in ("mean", "std"))
            self._state_stats = (mean, std)
        self.model = ParkformerModel(config)
        if config.mirror_ensemble or config.mirror_augment_prob > 0:
            mirror_token_permutation(
                self.model.tokenizer
            )  # raises here, not mid-run, on asymmetric steer bins
        # ensemble_paths: the member policies (only their networks decode) and their saved state statistics. A
        # plain list, not registered submodules: the members are not this checkpoint's weights.
        self._members: list[tuple[ParkformerPolicy, tuple[Tensor, Tensor]]] = self._load_members()
        self.reset()

    @classmethod
    def from_pretrained(cls, pretrained_name_or_path: str | Path, **kwargs: Any) -> ParkformerPolicy:
        """LeRobot's loader, plus the raw state statistics from a local checkpoint's saved preprocessor when the
        decoding or a rule reads raw speeds (``decoding="sample_standing"``, ``pedestrian_guard``, ``obstacle_brake``,
        ``park_hold``, ...) and no ``dataset_stats`` were passed."""
        policy = super().from_pretrained(pretrained_name_or_path, **kwargs)
        needs_raw_state = (
            policy.config.decoding == "sample_standing"
            or (
                policy.config.decoding == "steer_mean"
                and not (policy.config.steer_mean_when_standing and policy.config.steer_mean_in_forward)
            )
            or policy.config.pedestrian_guard != "none"
            or policy.config.arc_hazard_input
            or policy.config.mirror_ensemble
            or policy.config.obstacle_brake
            or policy.config.obstacle_slow_speed > 0
            or policy.config.pedal_mean_moving
            or policy.config.park_hold
            or bool(policy.config.ensemble_paths)
        )
        if policy._state_stats is None and needs_raw_state:
            policy._state_stats = saved_state_stats(Path(pretrained_name_or_path))
        return policy

    def _load_members(self) -> list[tuple[ParkformerPolicy, tuple[Tensor, Tensor]]]:
        """``ensemble_paths``: each member checkpoint loaded as a policy (its own ``ensemble_paths`` emptied; only
        its network is used) with its saved ``observation.state`` (mean, std). Raises ValueError naming a folder
        that is no ParkFormer checkpoint or whose vocabulary, perception or input shapes differ from this one's."""
        from lerobot.configs.policies import PreTrainedConfig

        members = []
        for path in self.config.ensemble_paths:
            folder = Path(path)
            if not (folder / "config.json").is_file() or not (folder / "model.safetensors").is_file():
                raise ValueError(
                    f"ensemble_paths: {folder} is not a checkpoint folder (needs config.json and model.safetensors)"
                )
            cfg = PreTrainedConfig.from_pretrained(str(folder))
            if not isinstance(cfg, ParkformerConfig):
                raise ValueError(f"ensemble_paths: {folder} holds a {cfg.type!r} policy, not parkformer")
            cfg.ensemble_paths = []
            cfg.device = self.config.device
            cfg.pretrained_path = folder
            mine = {k: tuple(v.shape) for k, v in self.config.input_features.items()}
            theirs = {k: tuple(v.shape) for k, v in cfg.input_features.items()}
            for what, a, b in (
                ("action bins", self.config.action_bins, cfg.action_bins),
                ("perception", self.config.perception, cfg.perception),
                ("input features", mine, theirs),
            ):
                if a != b:
                    raise ValueError(
                        f"ensemble_paths: {folder} has other {what} than this policy: {b} vs {a}"
                    )
            member = ParkformerPolicy.from_pretrained(folder, config=cfg)
            member.eval()
            members.append((member, saved_state_stats(folder)))
        return members

    def _read_dataset_bins(self, dataset_meta: Any) -> None:
        root = getattr(dataset_meta, "root", None)
        bins = ActionBins.from_dataset_root(root) if root is not None else None
        if bins is None:
            logger.warning(
                "No meta/action_bins.json in the dataset; ParkFormer keeps the bins of its config."
            )
            return
        if bins == self.config.action_bins:
            return
        if self.config.pretrained_path:
            # The checkpoint's vocabulary is baked into its weights; keep it.
            logger.warning(
                "The dataset's action bins differ from the checkpoint's; keeping the checkpoint's."
            )
            return
        logger.info("ParkFormer tokenizer built from %s/meta/action_bins.json (sizes %s)", root, bins.sizes)
        self.config.set_action_bins(bins)

    def get_optim_params(self) -> Any:
        """All parameters; with ``arc_hazard_lr_scale`` != 1 the hazard map in a group of its own at that scale."""
        cfg = self.config
        if not cfg.arc_hazard_input or cfg.arc_hazard_lr_scale == 1.0:
            return self.parameters()
        hazard = [p for n, p in self.named_parameters() if n.startswith("model.hazard_embed.")]
        rest = [p for n, p in self.named_parameters() if not n.startswith("model.hazard_embed.")]
        return [{"params": rest}, {"params": hazard, "lr": cfg.optimizer_lr * cfg.arc_hazard_lr_scale}]

    def reset(self) -> None:
        """Clear the queue of predicted actions (call at the start of each episode)."""
        self._action_queue: deque[Tensor] = deque(maxlen=self.config.n_action_steps)
        # pedestrian_guard="arc_resume": (B,) bool, the rows whose car the guard has held and not yet seen moving.
        self._guard_marked: Tensor | None = None
        # pedestrian_guard_unstall_steps > 0: (B,) long, consecutive steps each row's car has stood.
        self._standing_steps: Tensor | None = None
        # park_hold_late_steps > 0: select_action calls since this reset (every row steps together, as in
        # lerobot-eval's rollout and the benchmark's batches).
        self._step_index = 0

    # --- input validation --------------------------------------------------------------------------------
    def _check_batch(self, batch: dict[str, Tensor]) -> None:
        """Raise ValueError naming the first missing or misshapen feature."""
        cfg = self.config
        for key in cfg.required_input_keys():
            if key not in batch:
                # The one a user hits first: lerobot-eval of a bev_gt checkpoint without the env's raster.
                hint = (
                    " (a perception=bev_gt policy needs the env's GT BEV: lerobot-eval ... --env.bev=true)"
                    if key == OBS_BEV
                    else ""
                )
                raise ValueError(
                    f"ParkFormer input feature '{key}' is missing from the batch (keys: {sorted(batch)}){hint}"
                )
        b = batch[OBS_GOAL].shape[0] if batch[OBS_GOAL].ndim else 0

        def expect(key: str, shape: tuple[int, ...]) -> None:
            got = tuple(batch[key].shape)
            if got != (b, *shape):
                raise ValueError(f"ParkFormer input feature '{key}' must have shape (B, {shape}), got {got}")

        expect(OBS_GOAL, (GOAL_DIM,))
        state_dim = max(cfg.ego_state_indices) + 1
        if (
            batch[OBS_STATE].ndim != 2
            or batch[OBS_STATE].shape[0] != b
            or batch[OBS_STATE].shape[1] < state_dim
        ):
            raise ValueError(
                f"ParkFormer input feature '{OBS_STATE}' must have shape (B, >= {state_dim}), "
                f"got {tuple(batch[OBS_STATE].shape)}"
            )
        if cfg.perception == "cameras":
            h, w = cfg.image_size
            for key in cfg.camera_keys:
                expect(key, (3, h, w))
        else:
            got = tuple(batch[OBS_BEV].shape)
            if not ((len(got) == 4 and got[:2] == (b, NUM_BEV_CLASSES)) or (len(got) == 3 and got[0] == b)):
                raise ValueError(
                    f"ParkFormer input feature '{OBS_BEV}' must be (B, {NUM_BEV_CLASSES}, r, c) masks or (B, r, c) "
                    f"bit-packed, got {got}"
                )
        if cfg.use_pedestrians:
            got = tuple(batch[OBS_PEDESTRIANS].shape)
            if len(got) != 4 or got[0] != b or got[3] != PED_FEATURES:
                raise ValueError(
                    f"ParkFormer input feature '{OBS_PEDESTRIANS}' must be (B, K, H, {PED_FEATURES}), got {got}"
                )

    # --- inference ---------------------------------------------------------------------------------------
    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs: Any) -> Tensor:
        """All predicted steps: (B, n_future_steps, 3) in env units."""
        self.eval()
        self._check_batch(batch)
        memory, mirror_rows, members = self._action_memory(batch)
        return self.model.generate(
            memory,
            self.config.n_future_steps,
            kwargs.get("generator"),
            self._sample_first(batch),
            mirror_rows=mirror_rows,
            steer_mean_rows=self._steer_mean_rows(batch),
            members=members,
            pedal_mean_rows=self._pedal_mean_rows(batch),
        )

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs: Any) -> Tensor:
        """The next control (B, 3). Predicts every ``n_action_steps`` calls; only the needed steps are decoded."""
        self.eval()
        memory, mirror_rows, members = None, None, None
        if not self._action_queue:
            self._check_batch(batch)
            memory, mirror_rows, members = self._action_memory(batch)
            n_act, lead = self.config.n_action_steps, self.config.steer_lead_steps
            actions = self.model.generate(
                memory,
                n_act + lead,
                kwargs.get("generator"),
                self._sample_first(batch),
                mirror_rows=mirror_rows,
                steer_mean_rows=self._steer_mean_rows(batch),
                members=members,
                pedal_mean_rows=self._pedal_mean_rows(batch),
            )
            if lead:
                # (B, n_act, 3): each step's pedal and gear, the steer of the step ``lead`` later.
                steer = actions[:, lead : lead + n_act, 1:2]
                actions = torch.cat([actions[:, :n_act, :1], steer, actions[:, :n_act, 2:]], dim=-1)
            self._action_queue.extend(actions.transpose(0, 1))
        action = self._action_queue.popleft()
        if self.config.pedestrian_guard != "none":
            # Checked on every step's observation, also for queued actions: the walkers move in between.
            action, held = self.guard(batch, action)
            if self.config.pedestrian_guard == "arc_resume":
                # n_action_steps is 1 here (the config checks it), so memory is this step's.
                action = self._guard_resume(
                    batch, memory, action, held, kwargs.get("generator"), mirror_rows, members
                )
        if self.config.obstacle_slow_speed > 0:
            action = self._obstacle_slow(batch, action)
        if self.config.obstacle_brake:
            action = self._obstacle_brake(batch, action)
        if self.config.park_hold:
            action = self._park_hold(batch, action)
        self._step_index += 1
        return action

    def _park_hold(self, batch: dict[str, Tensor], action: Tensor) -> Tensor:
        """``park_hold``: (B, 3) -> (B, 3), a full brake for the rows whose car is slow and inside the hold's box
        about the slot centre (read from the goal input: the slot in the ego frame, (B, 3) x, y m and yaw rad); the
        box's heading bound is ``park_hold_late_yaw_deg`` from step ``park_hold_late_steps`` on, where that is set."""
        cfg = self.config
        goal = batch[OBS_GOAL].float()
        near = _goal_distance(batch) <= cfg.park_hold_radius_m
        yaw = torch.remainder(goal[:, 2] + math.pi, 2.0 * math.pi) - math.pi  # wrapped to [-pi, pi)
        yaw = torch.minimum(yaw.abs(), math.pi - yaw.abs())  # against the slot axis, either way round
        late = 0 < cfg.park_hold_late_steps <= self._step_index  # this call is step _step_index (0-based)
        aligned = yaw <= math.radians(cfg.park_hold_late_yaw_deg if late else cfg.park_hold_yaw_deg)
        slow = self._raw_state_entry(batch, 0, "park_hold").abs() <= cfg.park_hold_speed
        hold = near & aligned & slow
        held = action.clone()
        held[hold, 0] = FULL_BRAKE
        return held

    def _sweep_rows(
        self, batch: dict[str, Tensor], action: Tensor, needed_by: str
    ) -> tuple[Tensor, Tensor, Tensor]:
        """The rows the obstacle rules sweep, for controls ``action`` (B, 3): (raw speed (B,), rows (B,) bool: moving,
        or standing and about to pull away, reverse (B,) bool: the gear swept in, the motion's while the car moves and
        the decoded one at a standstill). A throttle pushes along the engaged gear, which is the motion's while the
        car moves (a gear engages at a standstill only)."""
        speed = self._raw_state_entry(batch, 0, needed_by)
        moving = speed.abs() >= self.config.standstill_speed
        rows = moving | (action[:, 0] > 0.0)
        reverse = torch.where(moving, speed < 0.0, action[:, 2] > 0.5)
        return speed, rows, reverse

    def _obstacle_slow(self, batch: dict[str, Tensor], action: Tensor) -> Tensor:
        """``obstacle_slow_speed``: (B, 3) -> (B, 3), the pedal capped by the expert tracker's speed law towards the
        limit for the rows whose outline swept ``obstacle_slow_lookahead_m`` along their arc meets a parked car or an
        obstacle of the batch's GT BEV raster (and, with ``obstacle_slow_goal_radius_m``, whose centre is farther
        than that from the slot centre)."""
        cfg = self.config
        speed, rows, reverse = self._sweep_rows(batch, action, "obstacle_slow_speed")
        if cfg.obstacle_slow_goal_radius_m > 0:
            rows = rows & (_goal_distance(batch) > cfg.obstacle_slow_goal_radius_m)
        if not rows.any():
            return action
        near = self._arc_blocked(
            batch,
            rows,
            reverse,
            cfg.obstacle_slow_lookahead_m,
            cfg.obstacle_slow_margin_m,
            "obstacle_slow_speed",
        )
        accel = _SPEED_GAIN * (cfg.obstacle_slow_speed - speed.abs())
        law = torch.where(accel >= 0, accel / _CAR.max_accel, accel / _CAR.max_brake).clamp(-1.0, 1.0)
        slowed = action.clone()
        slowed[:, 0] = torch.where(near, torch.minimum(action[:, 0], law.to(action.dtype)), action[:, 0])
        return slowed

    def _obstacle_brake(self, batch: dict[str, Tensor], action: Tensor) -> Tensor:
        """``obstacle_brake``: (B, 3) -> (B, 3), a full brake for the rows whose stopping arc meets a parked car or
        an obstacle of the batch's GT BEV raster."""
        cfg = self.config
        speed, rows, reverse = self._sweep_rows(batch, action, "obstacle_brake")
        if not rows.any():
            return action
        moving = speed.abs() >= cfg.standstill_speed
        throttle = None
        if cfg.obstacle_brake_pedal_aware:
            # The pedal pushes in the engaged gear (which changes only at a standstill, to the decoded one).
            engaged = self._raw_state_entry(batch, GEAR_STATE_INDEX, "obstacle_brake_pedal_aware") > 0.5
            along = ~moving | (engaged == reverse)
            throttle = torch.where(along, action[:, 0].clamp(min=0.0), torch.zeros_like(speed))
            throttle = throttle.detach().cpu().double().numpy()
        length = stopping_lengths(
            speed.detach().cpu().double().numpy(),
            cfg.obstacle_brake_reaction_s,
            cfg.obstacle_brake_extra_m,
            throttle=throttle,
        )
        hit = self._arc_blocked(
            batch, rows, reverse, length, cfg.obstacle_brake_margin_m, "obstacle_brake", 0.05
        )
        braked = action.clone()
        braked[hit, 0] = FULL_BRAKE
        return braked

    def _guard_resume(
        self,
        batch: dict[str, Tensor],
        memory: Tensor,
        action: Tensor,
        held: Tensor,
        generator: Any,
        mirror_rows: Tensor | None = None,
        members: list[tuple[ParkformerModel, Tensor]] | None = None,
    ) -> Tensor:
        """``pedestrian_guard="arc_resume"``: pull a car the guard has stopped away again (B, 3) -> (B, 3).

        With ``pedestrian_guard_unstall_steps`` > 0, also a car that has stood that many steps in a row."""
        cfg = self.config
        speed = self._raw_state_entry(batch, 0, "pedestrian_guard='arc_resume'").abs()
        marked = self._guard_marked
        if marked is None or marked.shape != held.shape:
            marked = torch.zeros_like(held)
        goal_far = _goal_distance(batch) >= cfg.pedestrian_guard_goal_radius_m
        standing = speed < cfg.standstill_speed
        candidates = marked
        if cfg.pedestrian_guard_unstall_steps > 0:
            count = self._standing_steps
            if count is None or count.shape != held.shape:
                count = torch.zeros(held.shape, dtype=torch.long, device=held.device)
            # Counted with this step: with N = 10 a car is resumed on its 10th standing step in a row.
            count = torch.where(standing, count + 1, torch.zeros_like(count))
            self._standing_steps = count
            candidates = marked | (count >= cfg.pedestrian_guard_unstall_steps)
        resume = candidates & ~held & standing & (action[:, 0] <= 0.0) & goal_far
        if resume.any():
            sample_first = self._sample_first(batch)
            forced = self.model.generate(
                memory,
                1,
                generator,
                sample_first,
                go_first=resume,
                mirror_rows=mirror_rows,
                steer_mean_rows=self._steer_mean_rows(batch),
                members=members,
                pedal_mean_rows=self._pedal_mean_rows(batch),
            )[:, 0]
            forced, forced_held = self.guard(batch, forced)  # the forced gear may point the arc elsewhere
            if cfg.pedestrian_guard_pullaway_check_m > 0:
                resume = resume & ~self._pullaway_blocked(batch, forced, resume)
            action = torch.where(resume[:, None], forced, action)
            held = held | (resume & forced_held)
        self._guard_marked = (marked | held) & ~(~held & (speed >= cfg.pedestrian_guard_resume_speed))
        return action

    def _pullaway_blocked(self, batch: dict[str, Tensor], forced: Tensor, rows: Tensor) -> Tensor:
        """``pedestrian_guard_pullaway_check_m``: (B,) bool, the ``rows`` whose forced action (B, 3) would sweep the
        car into a parked car or an obstacle of the batch's GT BEV raster (:func:`~lerobot_parkformer.guard.arc_blocked`)."""
        cfg = self.config
        return self._arc_blocked(
            batch,
            rows,
            forced[:, 2] > 0.5,
            cfg.pedestrian_guard_pullaway_check_m,
            cfg.pedestrian_guard_pullaway_margin_m,
            "pedestrian_guard_pullaway_check_m",
        )

    def _arc_blocked(
        self,
        batch: dict[str, Tensor],
        rows: Tensor,
        reverse: Tensor,
        length: float | np.ndarray,
        margin: float,
        needed_by: str,
        step: float = 0.25,
    ) -> Tensor:
        """(B,) bool: the ``rows`` (B,) bool (at least one) whose outline swept ``length`` m (one, or (B,) each)
        along the arc of the current road-wheel angle, in reverse where ``reverse`` (B,) bool, covers a parked car or
        an obstacle of the batch's GT BEV raster (:func:`~lerobot_parkformer.guard.arc_blocked`)."""
        blocked = torch.zeros_like(rows)
        idx = torch.nonzero(rows).flatten()
        raster = self.model.resample_bev(batch[OBS_BEV][idx])  # (n, 5, rows, cols) {0, 1}
        occupied = raster[:, [BEV_CLASSES.index("vehicle"), BEV_CLASSES.index("obstacle")]].amax(dim=1) > 0.5
        wheel = self._raw_state_entry(batch, STEER_STATE_INDEX, needed_by)[idx]
        cell_x, cell_y = self.config.bev_spec.cell_centres()
        idx_np = idx.cpu().numpy()
        hit = arc_blocked(
            occupied.cpu().numpy(),
            cell_x,
            cell_y,
            wheel.detach().cpu().double().numpy(),
            reverse[idx].cpu().numpy(),
            length if np.isscalar(length) else np.asarray(length)[idx_np],
            margin,
            step=step,
        )
        blocked[idx] = torch.from_numpy(hit).to(rows.device)
        return blocked

    def guard(self, batch: dict[str, Tensor], actions: Tensor) -> tuple[Tensor, Tensor]:
        """``pedestrian_guard`` on selected controls (B, 3) -> (guarded controls (B, 3), held (B,) bool).

        The batch's state is normalized; the guard reads the raw speed and wheel angle."""
        needed_by = f"pedestrian_guard={self.config.pedestrian_guard!r}"
        if OBS_PEDESTRIANS not in batch:
            raise ValueError(f"{needed_by} needs '{OBS_PEDESTRIANS}' in the batch")
        speed = self._raw_state_entry(batch, 0, needed_by)
        wheel = self._raw_state_entry(batch, STEER_STATE_INDEX, needed_by)
        config = YieldConfig(margin=self.config.pedestrian_guard_margin_m)
        lookahead = None
        if self.config.pedestrian_guard_lookahead_m > 0:
            lookahead = guard_lookaheads(
                speed.detach().cpu().double().numpy(), self.config.pedestrian_guard_lookahead_m, config=config
            )
        return guard_actions(
            actions, batch[OBS_PEDESTRIANS], speed, wheel, config=config, lookahead=lookahead
        )

    @torch.no_grad()
    def pedal_go_probability(self, batch: dict[str, Tensor]) -> Tensor:
        """(B,) probability the network gives to a throttle (> 0) as its next pedal token: 1 - P(brake or coast)."""
        self.eval()
        self._check_batch(batch)
        memory, _ = self.encode(batch)
        probs = self.model.first_pedal_distribution(memory)
        lo, hi = self.model.tokenizer.id_range(0)
        return (probs * self.model.go_ids[lo:hi]).sum(dim=-1)

    @torch.no_grad()
    def explain(self, batch: dict[str, Tensor]) -> dict[str, Tensor | None]:
        """What the paper visualizes, for one batch.

        Returns:
            goal_attention: (B, heads, G, G) attention of the goal query over the BEV token grid (row = ego x
                forward, col = ego y left; None with goal_fusion="concat").
            goal_attention_mean: (B, G, G) mean over heads (or None).
            pedestrian_prediction: (B, K, F, 2) predicted positions, metres, ego frame (None without pedestrians).
            pedestrian_present: (B, K) bool, pedestrians present now (None without pedestrians).
            actions: (B, n_future_steps, 3) the decoded controls.
            bev_extent: (4,) [x_min, x_max, y_min, y_max] metres covered by the grid.
        """
        self.eval()
        self._check_batch(batch)
        memory, aux = self.encode(batch)
        g = self.config.token_grid
        att = aux.get("goal_attention")
        att = att.reshape(att.shape[0], att.shape[1], g, g) if att is not None else None
        cfg = self.config
        return {
            "goal_attention": att,
            "goal_attention_mean": att.mean(1) if att is not None else None,
            "pedestrian_prediction": aux["ped_pred"],
            "pedestrian_present": aux["ped_present"],
            "actions": self.model.generate(memory, cfg.n_future_steps),
            "bev_extent": torch.tensor([cfg.bev_x_min, cfg.bev_x_max, cfg.bev_y_min, cfg.bev_y_max]),
        }

    def encode(self, batch: dict[str, Tensor], with_future: bool = False) -> tuple[Tensor, dict[str, Any]]:
        """:meth:`ParkformerModel.encode` with the inputs the policy derives from the batch (``arc_hazard_input``)."""
        hazard = self.arc_hazard(batch) if self.config.arc_hazard_input else None
        return self.model.encode(batch, with_future=with_future, arc_hazard=hazard)

    def _action_memory(
        self, batch: dict[str, Tensor]
    ) -> tuple[Tensor, Tensor | None, list[tuple[ParkformerModel, Tensor]]]:
        """The memory the actions are decoded from, the rows the mirror ensemble mirrors, and the ensemble's
        members with their memories: (B, N, D), None and [] alone; with ``mirror_ensemble`` (2B, N, D), the batch
        followed by the mirror image of its samples of ``mirror_ensemble_scenarios`` and by its other samples
        themselves (:mod:`lerobot_parkformer.mirror`), and those rows (B,) bool; with ``ensemble_paths`` one
        (network, memory) pair per member, each memory encoded by that member from the same rows."""
        inputs, rows = self._decoding_inputs(batch)
        members = [
            (member.model, member.encode(self._member_batch(inputs, stats))[0])
            for member, stats in self._members
        ]
        return self.encode(inputs)[0], rows, members

    def _member_batch(self, batch: dict[str, Tensor], stats: tuple[Tensor, Tensor]) -> dict[str, Tensor]:
        """The batch as an ensemble member with saved state statistics ``stats`` (mean, std) reads it: its
        ``observation.state`` re-normalized from this policy's statistics to the member's (the same batch where
        they are equal)."""
        if self._state_stats is None:
            raise ValueError(
                "ensemble_paths needs this checkpoint's observation.state statistics to re-normalize the state "
                "for its members; load the policy from a local checkpoint folder or build it with dataset_stats"
            )
        state = batch[OBS_STATE]
        mean, std = (t.to(state.device) for t in self._state_stats)
        m_mean, m_std = (t.to(state.device) for t in stats)
        if torch.equal(mean, m_mean) and torch.equal(std, m_std):
            return batch
        out = dict(batch)
        out[OBS_STATE] = ((state.float() * std + mean) - m_mean) / m_std
        return out

    def _decoding_inputs(self, batch: dict[str, Tensor]) -> tuple[dict[str, Tensor], Tensor | None]:
        """The rows every network encodes for decoding, and the rows the mirror ensemble mirrors: the batch and
        None, or with ``mirror_ensemble`` the paired batch (2B rows) and those rows (B,) bool."""
        cfg = self.config
        if not cfg.mirror_ensemble:
            return batch, None
        if self._state_stats is None:
            raise ValueError(
                "mirror_ensemble needs the dataset's observation.state statistics to mirror the normalized "
                "steer angle; build the policy with dataset_stats or load it from a local checkpoint folder"
            )
        if set(cfg.mirror_ensemble_scenarios) == set(TASK_DESCRIPTIONS):
            rows = torch.ones(batch[OBS_STATE].shape[0], dtype=torch.bool, device=batch[OBS_STATE].device)
            mirrored = mirror_batch(batch, *self._state_stats)
        else:
            rows = scenario_rows(batch, cfg.mirror_ensemble_scenarios, "mirror_ensemble")
            if not rows.any():  # nothing to mirror (a street batch): the network alone, at its own cost
                return batch, None
            mirrored = where_rows(rows, mirror_batch(batch, *self._state_stats), batch)
        return paired_batch(batch, mirrored), rows

    def _mirror_augment(self, batch: dict[str, Tensor]) -> tuple[dict[str, Tensor], Tensor]:
        """``mirror_augment_prob``: the batch with each sample of ``mirror_augment_scenarios`` replaced, with that
        probability, by its mirror image (:func:`~lerobot_parkformer.mirror.mirror_batch`, actions' steer
        negated), and the (B,) bool rows replaced. Draws from torch's global generator, which lerobot-train
        seeds."""
        cfg = self.config
        if self._state_stats is None:
            raise ValueError(
                "mirror_augment_prob > 0 needs the dataset's observation.state statistics to mirror the "
                "normalized steer angle (lerobot-train passes them, except on --resume: restart the run instead)"
            )
        eligible = scenario_rows(batch, cfg.mirror_augment_scenarios, "mirror_augment_prob > 0")
        rows = eligible & (torch.rand(eligible.shape[0], device=eligible.device) < cfg.mirror_augment_prob)
        if not rows.any():
            return batch, rows
        mirrored = mirror_batch(batch, *self._state_stats)
        mirrored[ACTION] = batch[ACTION] * torch.tensor([1.0, -1.0, 1.0], device=batch[ACTION].device)
        return where_rows(rows, mirrored, batch), rows

    def arc_hazard(self, batch: dict[str, Tensor]) -> Tensor:
        """(B, 2) float {0, 1}: the guard's arc test (the expert's defaults) on the batch's raw pedestrian history,
        speed and wheel angle, for the forward (column 0) and the reverse gear (column 1)."""
        needed_by = "arc_hazard_input"
        speed = self._raw_state_entry(batch, 0, needed_by).detach().cpu().double().numpy()
        wheel = self._raw_state_entry(batch, STEER_STATE_INDEX, needed_by).detach().cpu().double().numpy()
        pedestrians = batch[OBS_PEDESTRIANS].detach().cpu().double().numpy()
        gears = [np.full(len(speed), reverse) for reverse in (False, True)]
        hazard = np.stack([arc_hazards(pedestrians, speed, wheel, g) for g in gears], axis=-1)
        return torch.from_numpy(hazard).to(device=batch[OBS_STATE].device, dtype=torch.float32)

    # --- training ----------------------------------------------------------------------------------------
    def _sample_first(self, batch: dict[str, Tensor]) -> Tensor | None:
        """(B,) bool rows whose next pedal is sampled: the standing cars under ``decoding="sample_standing"``."""
        if self.config.decoding != "sample_standing":
            return None
        return self._standing(batch, 'decoding="sample_standing"')

    def _steer_mean_rows(self, batch: dict[str, Tensor]) -> Tensor | None:
        """(B,) bool rows whose steer is decoded by its mean under ``decoding="steer_mean"``: the moving cars
        with ``steer_mean_when_standing=False``, the cars in reverse gear with ``steer_mean_in_forward=False``
        (both: the moving reversing cars); None for all rows (both true, or no ``steer_mean``)."""
        cfg = self.config
        if cfg.decoding != "steer_mean" or (cfg.steer_mean_when_standing and cfg.steer_mean_in_forward):
            return None
        rows = torch.ones(batch[OBS_STATE].shape[0], dtype=torch.bool, device=batch[OBS_STATE].device)
        if not cfg.steer_mean_when_standing:
            rows &= ~self._standing(batch, "steer_mean_when_standing=False")
        if not cfg.steer_mean_in_forward:
            rows &= self._raw_state_entry(batch, GEAR_STATE_INDEX, "steer_mean_in_forward=False") > 0.5
        return rows

    def _pedal_mean_rows(self, batch: dict[str, Tensor]) -> Tensor | None:
        """(B,) bool rows whose pedal is decoded by its mean under ``pedal_mean_moving``: the moving cars; None
        (no row) with the option off."""
        if not self.config.pedal_mean_moving:
            return None
        return ~self._standing(batch, "pedal_mean_moving")

    def _standing(self, batch: dict[str, Tensor], needed_by: str) -> Tensor:
        """(B,) bool: the cars whose raw |speed| is below ``standstill_speed``."""
        return self._raw_state_entry(batch, 0, needed_by).abs() < self.config.standstill_speed

    def _raw_state_entry(self, batch: dict[str, Tensor], index: int, needed_by: str) -> Tensor:
        """(B,) entry ``index`` of the batch's ``observation.state`` with the MEAN_STD normalization undone."""
        if self._state_stats is None or self._state_stats[0].numel() <= index:
            raise ValueError(
                f"{needed_by} needs the dataset's observation.state statistics to read raw state entry {index} "
                "(the batch's state is normalized); build the policy with dataset_stats (lerobot-train does, "
                "except on --resume: restart the run instead)"
            )
        mean, std = (t[index].to(batch[OBS_STATE].device) for t in self._state_stats)
        return batch[OBS_STATE][:, index].float() * std + mean

    def _pedestrian_close(self, batch: dict[str, Tensor]) -> Tensor:
        """(B,) bool: a present pedestrian is within ``yield_radius_m`` of the ego centre in the current row of
        ``observation.pedestrians`` (B, K, H, 7), ego frame, metres."""
        now = batch[OBS_PEDESTRIANS][:, :, -1].float()  # (B, K, 7)
        dist = torch.linalg.vector_norm(now[..., :2], dim=-1)
        return ((now[..., PED_FEATURES - 1] > 0.5) & (dist < self.config.yield_radius_m)).any(dim=1)

    def _sample_weights(self, batch: dict[str, Tensor], actions: Tensor) -> Tensor:
        """Per-sample weight (B,) of the control loss: the product of ``hold_loss_weight``,
        ``near_pedestrian_loss_weight``, ``yield_loss_weight``, ``go_loss_weight``, ``steer_change_loss_weight``,
        ``brake_onset_loss_weight`` and ``start_loss_weight`` where each applies (see the config).

        actions: (B, T+1, 3) the target chunk in env units.
        """
        cfg = self.config
        weight = actions.new_ones(actions.shape[0])
        if (
            cfg.hold_loss_weight == 1.0
            and cfg.yield_loss_weight == 1.0
            and cfg.near_pedestrian_loss_weight == 1.0
            and cfg.go_loss_weight == 1.0
            and cfg.start_loss_weight == 1.0
            and cfg.steer_change_loss_weight == 1.0
            and cfg.brake_onset_loss_weight == 1.0
        ):
            return weight
        brake = actions[..., 0] <= float(self.model.tokenizer.axis_values(0).min()) + 1e-6  # (B, T+1)
        if cfg.hold_loss_weight != 1.0:
            # Whole chunks of full brake (padding counts as brake: an episode's final stop).
            full_brake = brake
            if f"{ACTION}_is_pad" in batch:
                full_brake = full_brake | batch[f"{ACTION}_is_pad"].bool()
            weight = torch.where(full_brake.all(dim=1), weight * cfg.hold_loss_weight, weight)
        if (
            cfg.yield_loss_weight != 1.0 or cfg.near_pedestrian_loss_weight != 1.0
        ) and OBS_PEDESTRIANS in batch:
            close = self._pedestrian_close(batch)
            # Every sample with a pedestrian close: the states where the pedestrian decides go or hold.
            weight = torch.where(close, weight * cfg.near_pedestrian_loss_weight, weight)
            # Of those, a full brake now: the frames where the expert yields (a proxy; the data does not say why
            # the expert brakes).
            weight = torch.where(close & brake[:, 0], weight * cfg.yield_loss_weight, weight)
        if cfg.go_loss_weight != 1.0:
            speed = self._raw_state_entry(batch, 0, "go_loss_weight")  # m/s
            pull_away = (speed.abs() < cfg.standstill_speed) & ~brake[:, 0]
            weight = torch.where(pull_away, weight * cfg.go_loss_weight, weight)
        if cfg.steer_change_loss_weight != 1.0:
            wheel = (
                self._raw_state_entry(batch, STEER_STATE_INDEX, "steer_change_loss_weight") / MAX_STEER_RAD
            )
            keyframe = (actions[:, 0, 1] - wheel).abs() > cfg.steer_change_threshold
            weight = torch.where(keyframe, weight * cfg.steer_change_loss_weight, weight)
        if cfg.brake_onset_loss_weight != 1.0:
            speed = self._raw_state_entry(batch, 0, "brake_onset_loss_weight")  # m/s, signed
            accel = self._raw_state_entry(batch, 1, "brake_onset_loss_weight")  # m/s^2 along the heading
            moving = speed.abs() >= cfg.standstill_speed
            # Deceleration against the direction of travel (reversing: a positive acceleration slows the car).
            braking_already = -accel * torch.sign(speed) >= cfg.brake_onset_decel
            onset = brake[:, 0] & moving & ~braking_already
            if cfg.brake_onset_near_pedestrian:
                if OBS_PEDESTRIANS not in batch:
                    raise ValueError(f"brake_onset_near_pedestrian needs '{OBS_PEDESTRIANS}' in the batch")
                onset = onset & self._pedestrian_close(batch)  # yield onsets only
            weight = torch.where(onset, weight * cfg.brake_onset_loss_weight, weight)
        if cfg.start_loss_weight != 1.0:
            if "timestamp" not in batch:
                raise ValueError(
                    "start_loss_weight needs the batch's 'timestamp' (seconds since the episode's first frame, "
                    "which LeRobotDataset items carry) to find the episode starts"
                )
            t = torch.as_tensor(batch["timestamp"], device=weight.device).reshape(-1).float()  # (B,)
            # The 1e-4 keeps the frame at exactly start_loss_seconds out despite float32 timestamps.
            start = t < cfg.start_loss_seconds - 1e-4
            weight = torch.where(start, weight * cfg.start_loss_weight, weight)
        return weight

    def _steer_only_mask(self, batch: dict[str, Tensor], weight: Tensor) -> Tensor:
        """(B, L) {0, 1} mask of the control-token losses for ``steer_only_from_episode``: 1 everywhere for the
        rows of earlier episodes; on the rows of that episode or later, 1 at the steer targets only (the target
        positions where the tokenizer allows the steer ids).

        weight: (B, L) the per-token weights it multiplies (for its shape, device and dtype).
        """
        if "episode_index" not in batch:
            raise KeyError(
                "steer_only_from_episode needs the batch's 'episode_index' (LeRobotDataset items carry it) to find "
                "the steer-only episodes"
            )
        episode = torch.as_tensor(batch["episode_index"], device=weight.device).reshape(-1)  # (B,)
        if episode.shape[0] != weight.shape[0]:
            raise ValueError(
                f"'episode_index' has {episode.shape[0]} entries for a batch of {weight.shape[0]} samples"
            )
        tok = self.model.tokenizer
        steer = tok.allowed[:, tok.offsets[1]].to(weight.device)  # (L,) the steer target positions
        late = episode >= self.config.steer_only_from_episode  # (B,)
        return torch.where(late[:, None], steer[None, :].to(weight.dtype), torch.ones_like(weight))

    def forward(self, batch: dict[str, Tensor]) -> tuple[Tensor, dict[str, float]]:
        """Training loss: control CE + weighted pedestrian / depth / BEV-segmentation losses."""
        cfg = self.config
        self._check_batch(batch)
        actions = batch[ACTION]
        if actions.ndim != 3 or actions.shape[1:] != (cfg.n_future_steps, 3):
            raise ValueError(
                f"'{ACTION}' must be (B, {cfg.n_future_steps}, 3) (action_delta_indices), got {tuple(actions.shape)}"
            )
        mirrored = None
        if self.training and cfg.mirror_augment_prob > 0:
            batch, mirrored = self._mirror_augment(batch)
            actions = batch[ACTION]
        memory, aux = self.encode(batch, with_future=True)
        tok = self.model.tokenizer
        tokens = tok.encode(actions, batch.get(f"{ACTION}_is_pad"))
        logits = self.model.decoder(tokens[:, :-1], memory)
        target = tokens[:, 1:]
        per_token = F.cross_entropy(
            logits.transpose(1, 2), target, ignore_index=tok.pad_id, reduction="none"
        )  # (B, L)
        keep = target != tok.pad_id
        sample_weight = self._sample_weights(batch, actions)  # (B,)
        weight = keep.float() * sample_weight[:, None]
        if cfg.steer_only_from_episode is not None:
            weight = weight * self._steer_only_mask(batch, weight)
        ctrl = (per_token * weight).sum() / weight.sum().clamp_min(1e-6)
        loss = ctrl
        info: dict[str, float] = {"ctrl_loss": ctrl.item()}
        if mirrored is not None:  # logged so that a task filter matching nothing shows in the training log
            info["mirrored"] = mirrored.float().mean().item()
        with torch.no_grad():
            pred = logits.masked_fill(~tok.allowed, float("-inf")).argmax(-1)
            info["token_acc"] = ((pred == target) & keep).sum().item() / max(int(keep.sum()), 1)
        if cfg.use_pedestrians and cfg.ped_loss_weight > 0 and OBS_PEDESTRIANS_FUTURE in batch:
            ped = trajectory_loss(aux["ped_pred"], batch[OBS_PEDESTRIANS_FUTURE].float(), aux["ped_present"])
            loss = loss + cfg.ped_loss_weight * ped
            info["ped_loss"] = ped.item()
        if "depth_logits" in aux and cfg.depth_loss_weight > 0 and OBS_DEPTH in batch:
            depth = self.model.depth_loss(aux["depth_logits"], batch[OBS_DEPTH])
            loss = loss + cfg.depth_loss_weight * depth
            info["depth_loss"] = depth.item()
        if "bev_features" in aux and cfg.bev_seg_loss_weight > 0 and OBS_BEV in batch:
            seg = self.model.seg_loss(aux["bev_features"], batch[OBS_BEV])
            loss = loss + cfg.bev_seg_loss_weight * seg
            info["seg_loss"] = seg.item()
        return loss, info


__all__ = ["ParkformerPolicy", "ParkformerModel", "IMAGE_STRIDE"]
