"""Small building blocks shared by the ParkFormer modules: positional encodings, MLPs, conv blocks, attention."""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F  # noqa: N812
from torch import Tensor, nn


def sincos_1d(n: int, dim: int, temperature: float = 10000.0) -> Tensor:
    """Transformer sine-cosine encoding of positions 0..n-1: (n, dim). ``dim`` must be even."""
    if dim % 2:
        raise ValueError(f"sine-cosine encoding needs an even dimension, got {dim}")
    pos = torch.arange(n, dtype=torch.float32)[:, None]
    freq = torch.exp(-math.log(temperature) * torch.arange(0, dim, 2, dtype=torch.float32) / dim)
    pe = torch.zeros(n, dim)
    pe[:, 0::2] = torch.sin(pos * freq)
    pe[:, 1::2] = torch.cos(pos * freq)
    return pe


def sincos_2d(rows: int, cols: int, dim: int) -> Tensor:
    """2D sine-cosine encoding of a (rows, cols) grid, flattened row-major: (rows * cols, dim).

    The first half of the channels encodes the row (ego x), the second half the column (ego y), so the encoding
    of a token is a fixed function of its BEV cell. ``dim`` must be divisible by 4.
    """
    if dim % 4:
        raise ValueError(f"2D sine-cosine encoding needs a dimension divisible by 4, got {dim}")
    pe_r = sincos_1d(rows, dim // 2)  # (rows, dim/2)
    pe_c = sincos_1d(cols, dim // 2)  # (cols, dim/2)
    pe = torch.cat([pe_r[:, None, :].expand(rows, cols, -1), pe_c[None, :, :].expand(rows, cols, -1)], dim=-1)
    return pe.reshape(rows * cols, dim)


class MLP(nn.Module):
    """Linear -> ReLU -> ... -> Linear. (..., in_dim) -> (..., out_dim)."""

    def __init__(self, in_dim: int, hidden_dim: int, out_dim: int, n_layers: int = 2) -> None:
        super().__init__()
        dims = [in_dim] + [hidden_dim] * (n_layers - 1) + [out_dim]
        layers: list[nn.Module] = []
        for i in range(n_layers):
            layers.append(nn.Linear(dims[i], dims[i + 1]))
            if i < n_layers - 1:
                layers.append(nn.ReLU(inplace=True))
        self.net = nn.Sequential(*layers)

    def forward(self, x: Tensor) -> Tensor:
        return self.net(x)


class ConvBNReLU(nn.Sequential):
    """Conv2d (no bias) -> BatchNorm -> ReLU. (B, c_in, H, W) -> (B, c_out, H / stride, W / stride)."""

    def __init__(self, c_in: int, c_out: int, kernel: int = 3, stride: int = 1) -> None:
        super().__init__(
            nn.Conv2d(c_in, c_out, kernel, stride=stride, padding=kernel // 2, bias=False),
            nn.BatchNorm2d(c_out),
            nn.ReLU(inplace=True),
        )


class ResBlock(nn.Module):
    """Basic ResNet block (two 3x3 convs, identity skip). (B, C, H, W) -> (B, C, H, W)."""

    def __init__(self, channels: int) -> None:
        super().__init__()
        self.conv1 = ConvBNReLU(channels, channels)
        self.conv2 = nn.Conv2d(channels, channels, 3, padding=1, bias=False)
        self.bn2 = nn.BatchNorm2d(channels)

    def forward(self, x: Tensor) -> Tensor:
        return F.relu(x + self.bn2(self.conv2(self.conv1(x))), inplace=True)


class CrossAttentionBlock(nn.Module):
    """Post-norm cross-attention + feed-forward block.

    query (B, Nq, d), context (B, Nk, d), optional key_padding_mask (B, Nk) True = ignore -> (B, Nq, d).
    """

    def __init__(self, dim: int, n_heads: int, ff_dim: int, dropout: float) -> None:
        super().__init__()
        self.attn = nn.MultiheadAttention(dim, n_heads, dropout=dropout, batch_first=True)
        self.norm1 = nn.LayerNorm(dim)
        self.ff = nn.Sequential(nn.Linear(dim, ff_dim), nn.ReLU(inplace=True), nn.Linear(ff_dim, dim))
        self.norm2 = nn.LayerNorm(dim)
        self.dropout = nn.Dropout(dropout)

    def forward(self, query: Tensor, context: Tensor, key_padding_mask: Tensor | None = None) -> Tensor:
        out, _ = self.attn(query, context, context, key_padding_mask=key_padding_mask, need_weights=False)
        x = self.norm1(query + self.dropout(out))
        return self.norm2(x + self.dropout(self.ff(x)))
