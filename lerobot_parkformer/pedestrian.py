"""Pedestrian trajectory predictor: a GRU encoder-decoder over the pedestrian history (ParkFormer III-D).

Inputs keep their geometry: positions, velocities and accelerations are divided by fixed isotropic constants (no
dataset mean/std), so a rotation of the scene is a rotation of the input, and 0 still means "here" / "at rest".
"""

from __future__ import annotations

import torch
import torch.nn.functional as F  # noqa: N812
from torch import Tensor, nn


class PedestrianPredictor(nn.Module):
    """GRU encoder-decoder predicting ``future_steps`` positions per pedestrian.

    history (B, K, H, 7) = [x, y, vx, vy, ax, ay, mask] in the ego frame ->
        positions (B, K, F, 2) metres in the ego frame, embeddings (B, K, F, out_dim).

    The decoder is autoregressive over positions: step f consumes the position of step f-1 (the last observed
    position at f = 0) through a linear projection ("a linear projection is used to normalize the ground-truth
    trajectory dimensions") and predicts a displacement. With teacher forcing (training only), each step consumes
    the ground-truth previous position instead, with probability ``teacher_forcing`` where it exists.
    """

    def __init__(
        self,
        hidden_dim: int,
        out_dim: int,
        future_steps: int,
        pos_scale: float,
        vel_scale: float,
        acc_scale: float,
        teacher_forcing: float,
    ) -> None:
        super().__init__()
        self.future_steps = future_steps
        self.teacher_forcing = teacher_forcing
        scale = torch.tensor([pos_scale] * 2 + [vel_scale] * 2 + [acc_scale] * 2 + [1.0])
        self.register_buffer("input_scale", scale, persistent=False)
        self.pos_scale = pos_scale
        self.in_proj = nn.Sequential(nn.Linear(7, hidden_dim), nn.ReLU(inplace=True))
        self.encoder = nn.GRU(hidden_dim, hidden_dim, batch_first=True)
        self.pos_proj = nn.Linear(2, hidden_dim)
        self.decoder = nn.GRUCell(hidden_dim, hidden_dim)
        self.delta_head = nn.Linear(hidden_dim, 2)
        self.emb_head = nn.Linear(hidden_dim, out_dim)

    def forward(self, history: Tensor, future: Tensor | None = None) -> tuple[Tensor, Tensor]:
        """history (B, K, H, 7); future (B, K, F, 3) ground truth [x, y, mask] for teacher forcing (or None)."""
        b, k, h, _ = history.shape
        x = (history / self.input_scale).reshape(b * k, h, 7)
        _, hid = self.encoder(self.in_proj(x))
        hid = hid[0]  # (B K, hidden)
        pos = x[:, -1, :2]  # last observed position, scaled (B K, 2)
        use_tf = self.training and future is not None and self.teacher_forcing > 0
        if use_tf:
            gt = (future[..., :2] / self.pos_scale).reshape(b * k, -1, 2)
            gt_mask = future[..., 2].reshape(b * k, -1) > 0.5
        positions, embeddings = [], []
        for f in range(self.future_steps):
            hid = self.decoder(self.pos_proj(pos), hid)
            pred = pos + self.delta_head(hid)
            positions.append(pred)
            embeddings.append(self.emb_head(hid))
            pos = pred
            if use_tf:
                take = (torch.rand(b * k, device=x.device) < self.teacher_forcing) & gt_mask[:, f]
                pos = torch.where(take[:, None], gt[:, f], pred)
        pos_out = torch.stack(positions, dim=1).reshape(b, k, self.future_steps, 2) * self.pos_scale
        emb_out = torch.stack(embeddings, dim=1).reshape(b, k, self.future_steps, -1)
        return pos_out, emb_out


def trajectory_loss(pred: Tensor, future: Tensor, present: Tensor) -> Tensor:
    """Masked smooth-L1 (metres) between pred (B, K, F, 2) and future (B, K, F, 3) [x, y, mask].

    Only steps where the pedestrian exists now (present (B, K) bool) and at that future step count; returns 0
    (with a graph) when nothing counts.
    """
    mask = (future[..., 2] > 0.5) & present[..., None]
    err = F.smooth_l1_loss(pred, future[..., :2], reduction="none").sum(-1)  # (B, K, F)
    n = mask.sum()
    return (err * mask).sum() / n.clamp(min=1)
