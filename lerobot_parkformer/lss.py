"""Lift-Splat-Shoot perception: surround images -> per-pixel depth distribution -> frustum -> BEV features.

Geometry comes from :mod:`gym_parking.rig` (intrinsics, camera->ego extrinsics, the BEV grid convention). Because
the rig is fixed, the BEV cell of every frustum point (camera, depth bin, feature row, feature col) is computed once
at construction and kept as an index buffer; splatting is then a single ``index_add_`` (sum pooling).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from torch import Tensor, nn

from gym_parking.rig import DEFAULT_RIG, BevSpec, CameraSpec

from .layers import ConvBNReLU, ResBlock

IMAGE_STRIDE = 8
"""Output stride of the image backbones (16 x 16 features for 128 x 128 images)."""


class CompactBackbone(nn.Module):
    """Small ResNet-style CNN trained from scratch: (B, 3, H, W) in [0, 1] -> (B, C, H / 8, W / 8).

    Three stride-2 conv stages; ``blocks[i]`` residual blocks follow the stride-4 (i = 0) and stride-8 (i = 1)
    stages. The defaults (channels (16, 32, 64), blocks (0, 1)) cost about 30 M multiply-adds per 128 x 128
    camera, the budget that keeps 10 Hz closed loop on two CPU threads with four cameras.
    """

    def __init__(self, channels: Sequence[int] = (16, 32, 64), blocks: Sequence[int] = (0, 1)) -> None:
        super().__init__()
        c0, c1, c2 = channels
        self.net = nn.Sequential(
            ConvBNReLU(3, c0, stride=2),
            ConvBNReLU(c0, c1, stride=2),
            *[ResBlock(c1) for _ in range(blocks[0])],
            ConvBNReLU(c1, c2, stride=2),
            *[ResBlock(c2) for _ in range(blocks[1])],
        )
        self.out_channels = c2

    def forward(self, images: Tensor) -> Tensor:
        # Images are in [0, 1]; centre them with fixed constants (no ImageNet statistics: trained from scratch).
        return self.net((images - 0.5) * 4.0)


class EfficientNetBackbone(nn.Module):
    """torchvision EfficientNet trunk cut at stride 8: (B, 3, H, W) in [0, 1] -> (B, C, H / 8, W / 8).

    The paper uses a pretrained EfficientNet-B4 (56 channels at stride 8). Nothing is downloaded: pass
    ``weights_path`` (a torchvision ``state_dict`` saved with ``torch.save`` or safetensors) to start from
    pretrained weights, otherwise it is trained from scratch.
    """

    def __init__(self, variant: str = "efficientnet_b4", weights_path: str | None = None) -> None:
        super().__init__()
        import torchvision

        if not hasattr(torchvision.models, variant):
            raise ValueError(f"Unknown torchvision backbone {variant!r}")
        model = getattr(torchvision.models, variant)(weights=None)
        if weights_path:
            if weights_path.endswith(".safetensors"):
                from safetensors.torch import load_file

                state = load_file(weights_path)
            else:
                state = torch.load(weights_path, map_location="cpu", weights_only=True)
            missing, _ = model.load_state_dict(state, strict=False)
            if any(k.startswith("features.") and int(k.split(".")[1]) < 4 for k in missing):
                raise ValueError(f"{weights_path} lacks weights of the stride-8 trunk of {variant}")
        # features[0] stem (s2), [1] MBConv (s1), [2] (s2), [3] (s2) -> stride 8.
        self.net = model.features[:4]
        with torch.no_grad():
            self.out_channels = int(self.net(torch.zeros(1, 3, 64, 64)).shape[1])
        self.register_buffer("mean", torch.tensor([0.485, 0.456, 0.406]).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor([0.229, 0.224, 0.225]).view(1, 3, 1, 1), persistent=False)

    def forward(self, images: Tensor) -> Tensor:
        # ImageNet statistics, because that is what torchvision's pretrained weights expect.
        return self.net((images - self.mean) / self.std)


def depth_bin_centres(n_bins: int, d_min: float, d_max: float) -> np.ndarray:
    """Centres of ``n_bins`` uniform depth bins over [d_min, d_max): (n_bins,) metres."""
    step = (d_max - d_min) / n_bins
    return d_min + (np.arange(n_bins) + 0.5) * step


def frustum_cells(
    rig: Sequence[CameraSpec],
    image_size: tuple[int, int],
    feat_size: tuple[int, int],
    depths: np.ndarray,
    bev: BevSpec,
    z_range: tuple[float, float],
) -> np.ndarray:
    """Flat BEV cell index of every frustum point, or -1 outside the grid / height range.

    Point (n, d, v, u) is the centre of feature pixel (v, u) of camera n (image pixel ((u + 0.5) s, (v + 0.5) s)
    with s the stride) at camera-frame z depth ``depths[d]``, lifted with K^-1 and the camera->ego extrinsics.

    Returns:
        (N_cam, D, h, w) int64; the index is ``row * cols + col`` in the :class:`BevSpec` convention.
    """
    height, width = image_size
    h, w = feat_size
    us = (np.arange(w) + 0.5) * (width / w)
    vs = (np.arange(h) + 0.5) * (height / h)
    uu, vv = np.meshgrid(us, vs)  # (h, w)
    pix = np.stack([uu, vv, np.ones_like(uu)], axis=-1)  # (h, w, 3)
    rows, cols = bev.shape
    out = np.empty((len(rig), len(depths), h, w), dtype=np.int64)
    for n, cam in enumerate(rig):
        k_inv = np.linalg.inv(cam.intrinsics(width, height))
        t = cam.extrinsics()
        rays = pix @ k_inv.T  # (h, w, 3), z = 1 in the camera frame
        pts_cam = depths[:, None, None, None] * rays[None]  # (D, h, w, 3)
        pts_ego = pts_cam @ t[:3, :3].T + t[:3, 3]
        i, j = bev.cell_of(pts_ego[..., 0], pts_ego[..., 1])
        z = pts_ego[..., 2]
        valid = (i >= 0) & (i < rows) & (j >= 0) & (j < cols) & (z >= z_range[0]) & (z <= z_range[1])
        out[n] = np.where(valid, i * cols + j, -1)
    return out


class LiftSplat(nn.Module):
    """Depth distribution + lift + splat.

    features (B, N_cam, C_img, h, w) -> bev (B, C, rows, cols), depth_logits (B, N_cam, D, h, w).

    Each feature pixel predicts D depth logits and C context channels (a 1x1 conv, as in LSS / E2E Parking); the
    frustum volume is ``softmax(depth) x context`` and every point is summed into its precomputed BEV cell.
    """

    def __init__(
        self,
        in_channels: int,
        out_channels: int,
        rig: Sequence[CameraSpec],
        image_size: tuple[int, int],
        bev: BevSpec,
        depth_bins: int,
        depth_range: tuple[float, float],
        z_range: tuple[float, float],
    ) -> None:
        super().__init__()
        self.n_cams = len(rig)
        self.depth_bins = depth_bins
        self.out_channels = out_channels
        self.bev_shape = bev.shape
        self.feat_size = (image_size[0] // IMAGE_STRIDE, image_size[1] // IMAGE_STRIDE)
        self.depth_head = nn.Conv2d(in_channels, depth_bins + out_channels, kernel_size=1)
        depths = depth_bin_centres(depth_bins, *depth_range)
        cells = torch.from_numpy(frustum_cells(rig, image_size, self.feat_size, depths, bev, z_range))
        # Only about a third of the frustum falls inside the grid and the height band, so the volume is built for
        # the valid points alone: point_index indexes the flattened (N, D, h, w) depth probabilities,
        # pixel_index the flattened (N, h, w) context pixels, cell_index the flattened BEV grid.
        n, d, h, w = cells.shape
        point = torch.nonzero(cells.reshape(-1) >= 0)[:, 0]
        cam, rem = point // (d * h * w), point % (h * w)
        self.register_buffer("point_index", point, persistent=False)
        self.register_buffer("pixel_index", cam * (h * w) + rem, persistent=False)
        self.register_buffer("cell_index", cells.reshape(-1)[point], persistent=False)
        self.n_valid_points = int(point.numel())

    def lift(self, features: Tensor) -> tuple[Tensor, Tensor]:
        """features (B, N, C_img, h, w) -> (depth_logits (B, N, D, h, w), context (B, N, C, h, w))."""
        b, n, c, h, w = features.shape
        out = self.depth_head(features.reshape(b * n, c, h, w)).reshape(b, n, -1, h, w)
        return out[:, :, : self.depth_bins], out[:, :, self.depth_bins :]

    def splat(self, depth_prob: Tensor, context: Tensor) -> Tensor:
        """depth_prob (B, N, D, h, w), context (B, N, C, h, w) -> bev (B, C, rows, cols) (sum pooling)."""
        b, c = depth_prob.shape[0], context.shape[2]
        prob = depth_prob.reshape(b, -1).index_select(1, self.point_index)  # (B, P)
        ctx = context.permute(0, 1, 3, 4, 2).reshape(b, -1, c).index_select(1, self.pixel_index)  # (B, P, C)
        rows, cols = self.bev_shape
        bev = ctx.new_zeros(b, rows * cols, c)
        bev.index_add_(1, self.cell_index, prob.unsqueeze(-1) * ctx)
        return bev.reshape(b, rows, cols, c).permute(0, 3, 1, 2)

    def forward(self, features: Tensor) -> tuple[Tensor, Tensor]:
        if features.shape[1] != self.n_cams or tuple(features.shape[-2:]) != self.feat_size:
            raise ValueError(
                f"LiftSplat expects (B, {self.n_cams}, C, {self.feat_size[0]}, {self.feat_size[1]}) features, "
                f"got {tuple(features.shape)}"
            )
        depth_logits, context = self.lift(features)
        bev = self.splat(depth_logits.softmax(dim=2), context)
        return bev, depth_logits


class BevEncoder(nn.Module):
    """ResNet-ish BEV CNN: (B, C_in, rows, cols) -> tokens (B, d, G, G).

    One stride-2 conv + residual block per entry of ``channels``, a 1x1 projection to ``d``, and an adaptive
    average pool to the token grid when the strides do not land on it exactly (e.g. 200 -> 25 -> 16).
    """

    def __init__(self, in_channels: int, channels: Sequence[int], out_dim: int, token_grid: int) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        c_prev = in_channels
        for c in channels:
            layers += [ConvBNReLU(c_prev, c, stride=2), ResBlock(c)]
            c_prev = c
        layers.append(nn.Conv2d(c_prev, out_dim, kernel_size=1))
        self.net = nn.Sequential(*layers)
        self.token_grid = token_grid

    def forward(self, bev: Tensor) -> Tensor:
        x = self.net(bev)
        if x.shape[-2:] != (self.token_grid, self.token_grid):
            x = F.adaptive_avg_pool2d(x, self.token_grid)
        return x


def select_rig(names: Sequence[str]) -> tuple[CameraSpec, ...]:
    """The :data:`DEFAULT_RIG` cameras named ``names``, in that order."""
    by_name = {c.name: c for c in DEFAULT_RIG}
    unknown = [n for n in names if n not in by_name]
    if unknown:
        raise ValueError(f"Unknown cameras {unknown}; the rig has {list(by_name)}")
    return tuple(by_name[n] for n in names)
