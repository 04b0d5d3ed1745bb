"""ParkFormer building blocks: output shapes, LSS geometry, ablation switches."""

import numpy as np
import pytest
import torch

from gym_parking.features import OBS_BEV, OBS_GOAL, OBS_PEDESTRIANS, OBS_STATE
from gym_parking.rig import DEFAULT_RIG, BevSpec, project_ego_points
from lerobot_parkformer.layers import sincos_2d
from lerobot_parkformer.lss import BevEncoder, CompactBackbone, LiftSplat, depth_bin_centres
from lerobot_parkformer.modeling_parkformer import (
    ControlDecoder,
    DecoderLayer,
    EgoPedestrianEncoder,
    GoalBevAttention,
    ParkformerModel,
)
from lerobot_parkformer.pedestrian import PedestrianPredictor, trajectory_loss
from lerobot_parkformer.testing import synthetic_batch, tiny_config

torch.manual_seed(0)


def test_backbone_and_bev_encoder_shapes():
    bb = CompactBackbone((8, 16, 32), (1, 1))
    assert bb(torch.rand(2, 3, 128, 128)).shape == (2, 32, 16, 16)
    enc = BevEncoder(16, [16, 32], out_dim=24, token_grid=16)
    assert enc(torch.rand(2, 16, 64, 64)).shape == (2, 24, 16, 16)
    # Strides that miss the token grid (200 -> 50) are pooled onto it.
    assert enc(torch.rand(1, 16, 200, 200)).shape == (1, 24, 16, 16)
    pe = sincos_2d(4, 5, 8)
    assert pe.shape == (20, 8) and torch.unique(pe, dim=0).shape[0] == 20


def test_liftsplat_shapes():
    spec = BevSpec(resolution=0.625)
    lss = LiftSplat(
        32, 16, DEFAULT_RIG, (64, 64), spec, depth_bins=12, depth_range=(0.5, 12.5), z_range=(-1, 3)
    )
    bev, depth = lss(torch.rand(2, 4, 32, 8, 8))
    assert bev.shape == (2, 16, 32, 32) and depth.shape == (2, 4, 12, 8, 8)
    with pytest.raises(ValueError, match="LiftSplat expects"):
        lss(torch.rand(2, 3, 32, 8, 8))


@pytest.mark.parametrize(
    ("cam_index", "v", "u", "k"), [(0, 10, 3, 20), (1, 12, 9, 6), (2, 14, 5, 10), (3, 9, 12, 3)]
)
def test_splat_puts_known_pixel_and_depth_into_right_cell(cam_index, v, u, k):
    """A feature lifted from feature pixel (v, u) at depth bin k of one camera lands in the BEV cell under it."""
    image, stride, n_bins = 128, 8, 48
    spec = BevSpec()  # the paper's 200 x 200 grid at 0.1 m: a sharp test
    lss = LiftSplat(4, 3, DEFAULT_RIG, (image, image), spec, n_bins, (0.5, 12.5), z_range=(-5.0, 5.0))
    h = w = image // stride
    prob = torch.zeros(1, 4, n_bins, h, w)
    prob[0, cam_index, k, v, u] = 1.0
    ctx = torch.zeros(1, 4, 3, h, w)
    ctx[0, cam_index, :, v, u] = torch.tensor([1.0, 2.0, 3.0])
    ctx[0, (cam_index + 1) % 4] = 5.0  # features of another camera with zero depth mass must not leak
    bev = lss.splat(prob, ctx)[0]  # (3, rows, cols)

    # Independent geometry: back-project the pixel centre at the bin-centre depth, check with the rig's
    # forward projection, and find the cell with BevSpec's own convention.
    cam = DEFAULT_RIG[cam_index]
    d = depth_bin_centres(n_bins, 0.5, 12.5)[k]
    pix = np.array([(u + 0.5) * stride, (v + 0.5) * stride, 1.0])
    p_cam = d * np.linalg.solve(cam.intrinsics(image, image), pix)
    t = cam.extrinsics()
    p_ego = t[:3, :3] @ p_cam + t[:3, 3]
    uv, z = project_ego_points(cam, p_ego[None], image, image)
    np.testing.assert_allclose(uv[0], pix[:2], atol=1e-6)
    np.testing.assert_allclose(z[0], d, atol=1e-9)
    i, j = spec.cell_of(p_ego[0], p_ego[1])
    nz = torch.nonzero(bev.abs().sum(0))
    assert nz.tolist() == [[int(i), int(j)]]
    torch.testing.assert_close(bev[:, i, j], torch.tensor([1.0, 2.0, 3.0]))


def test_goal_attention_pedestrian_and_decoder_shapes():
    ga = GoalBevAttention(32, 4, 64, 0.0, 10.0)
    out, att = ga(torch.rand(2, 64, 32), torch.rand(2, 3))
    assert out.shape == (2, 64, 32) and att.shape == (2, 4, 64)
    torch.testing.assert_close(att.sum(-1), torch.ones(2, 4))

    pp = PedestrianPredictor(16, 8, 10, 10.0, 2.0, 5.0, teacher_forcing=0.5)
    pos, emb = pp(torch.rand(3, 4, 10, 7))
    assert pos.shape == (3, 4, 10, 2) and emb.shape == (3, 4, 10, 8)
    fut = torch.rand(3, 4, 10, 3)
    loss = trajectory_loss(pos, fut, torch.ones(3, 4, dtype=torch.bool))
    assert loss.ndim == 0 and loss > 0
    # Absent pedestrians carry no loss.
    assert trajectory_loss(pos, fut, torch.zeros(3, 4, dtype=torch.bool)) == 0

    cfg = tiny_config()
    ep = EgoPedestrianEncoder(cfg, n_tokens=16)
    b = synthetic_batch(3)
    motion, pred, present = ep(b[OBS_STATE], b[OBS_PEDESTRIANS])
    assert motion.shape == (3, 16, cfg.d_motion) and pred.shape == (3, 4, 10, 2) and present.shape == (3, 4)
    # No pedestrian at all: the learned null key keeps the attention finite.
    motion0, _, _ = ep(b[OBS_STATE], torch.zeros(3, 4, 10, 7))
    assert torch.isfinite(motion0).all()

    layer = DecoderLayer(32, 4, 64, 0.0)
    mem_kv = layer.memory_kv(torch.rand(2, 16, 32))
    y, (k, v) = layer(torch.rand(2, 5, 32), mem_kv)
    assert y.shape == (2, 5, 32) and k.shape == (2, 4, 5, 8)
    dec = ControlDecoder(vocab_size=20, max_len=8, dim=32, n_heads=4, ff_dim=64, n_layers=2, dropout=0.0)
    assert dec(torch.randint(0, 20, (2, 7)), torch.rand(2, 16, 32)).shape == (2, 7, 20)


def test_model_encode_shapes():
    cfg = tiny_config(depth_loss_weight=1.0, bev_seg_loss_weight=1.0)
    model = ParkformerModel(cfg)
    memory, aux = model.encode(synthetic_batch(2), with_future=True)
    assert memory.shape == (2, cfg.fusion_token_grid**2, cfg.d_model + cfg.d_motion)
    assert aux["depth_logits"].shape == (2, 4, cfg.depth_bins, 8, 8)
    assert aux["bev_features"].shape == (2, cfg.lift_channels, 32, 32)
    assert aux["goal_attention"].shape == (2, cfg.n_heads, cfg.token_grid**2)
    assert aux["ped_pred"].shape == (2, 4, 10, 2)


def _ran_modules(model, batch):
    ran = set()
    hooks = [
        m.register_forward_hook(lambda mod, i, o, name=name: ran.add(name))
        for name, m in model.named_modules()
        if name
    ]
    memory, aux = model.encode(batch)
    for h in hooks:
        h.remove()
    return ran, memory, aux


def _grad_norm(model, batch, key):
    x = batch[key].clone().float().requires_grad_(True)
    memory, _ = model.encode({**batch, key: x})
    memory.sum().backward()
    return 0.0 if x.grad is None else float(x.grad.abs().sum())


def test_ablation_switches_change_the_graph():
    batch = synthetic_batch(2)
    full = ParkformerModel(tiny_config())
    ran, _, aux = _ran_modules(full, batch)
    assert {"backbone", "lss", "goal_attn", "motion.predictor", "motion.blocks.0"} <= ran
    assert _grad_norm(full, batch, OBS_PEDESTRIANS) > 0

    # use_pedestrians=False: no predictor, no ego-pedestrian attention; pedestrians do not affect the output.
    no_ped = ParkformerModel(tiny_config(use_pedestrians=False))
    assert not hasattr(no_ped.motion, "predictor")
    ran, _, aux = _ran_modules(no_ped, batch)
    assert not any(n.startswith("motion.predictor") or n.startswith("motion.blocks") for n in ran)
    assert aux["ped_pred"] is None
    assert no_ped.encode({k: v for k, v in batch.items() if k != OBS_PEDESTRIANS})[0].shape[0] == 2

    # goal_fusion="concat": no goal attention; the goal enters as an extra BEV channel.
    concat = ParkformerModel(tiny_config(goal_fusion="concat"))
    assert not hasattr(concat, "goal_attn")
    assert concat.bev_encoder.net[0][0].in_channels == tiny_config().lift_channels + 1
    ran, _, aux = _ran_modules(concat, batch)
    assert "goal_attention" not in aux and "goal_attn" not in ran
    raster = concat.goal_raster(torch.tensor([[0.0, 0.0, 0.0], [5.0, -3.0, 1.0]]))
    # The 0.8 m square: cells whose centre lies within 0.4 m of the goal on both axes (the yaw is ignored).
    spec = BevSpec(resolution=0.625)
    xs, ys = spec.cell_centres()
    for row, (gx, gy) in enumerate([(0.0, 0.0), (5.0, -3.0)]):
        expected = (np.abs(xs - gx) <= 0.4)[:, None] & (np.abs(ys - gy) <= 0.4)[None, :]
        np.testing.assert_array_equal(raster[row, 0].numpy().astype(bool), expected)
    assert raster.shape == (2, 1, 32, 32) and raster[0].sum() == 4 and raster[1].sum() == 2
    i, j = spec.cell_of(5.0, -3.0)
    assert raster[1, 0, i, j] == 1

    # perception="bev_gt": no image path; the output depends on observation.bev, not on the cameras.
    gt = ParkformerModel(tiny_config(perception="bev_gt"))
    assert not hasattr(gt, "backbone") and not hasattr(gt, "lss")
    ran, _, _ = _ran_modules(gt, batch)
    assert "bev_encoder" in ran and not any(n.startswith("backbone") for n in ran)
    assert _grad_norm(gt, batch, OBS_BEV) > 0
    b2 = {**batch, "observation.images.front": torch.rand_like(batch["observation.images.front"])}
    torch.testing.assert_close(gt.encode(batch)[0], gt.encode(b2)[0])
    assert _grad_norm(gt, batch, OBS_GOAL) > 0


def test_gt_bev_of_another_resolution_is_max_pooled_onto_the_grid():
    """The env's 200 x 200 raster at 0.1 m lands on the policy's 32 x 32 grid cell by cell (same extent)."""
    model = ParkformerModel(tiny_config(perception="bev_gt"))
    fine, coarse = BevSpec(), BevSpec(resolution=0.625)
    raster = torch.zeros(1, 5, *fine.shape)
    points = [(1, 3.27, -4.91), (3, -7.5, 8.05), (4, 9.95, -9.95)]
    for c, x, y in points:
        i, j = fine.cell_of(x, y)
        raster[0, c, i, j] = 1.0
    out = model.resample_bev(raster)
    assert out.shape == (1, 5, 32, 32) and out.sum() == len(points)
    for c, x, y in points:
        i, j = coarse.cell_of(x, y)
        assert out[0, c, i, j] == 1.0


def test_efficientnet_backbone_option(tmp_path):
    from lerobot_parkformer.lss import EfficientNetBackbone

    bb = EfficientNetBackbone("efficientnet_b0")
    x = torch.rand(1, 3, 64, 64)
    assert bb(x).shape == (1, bb.out_channels, 8, 8)
    # User-supplied weights (nothing is downloaded): a torchvision state_dict file is loaded into the trunk.
    import torchvision

    ref = torchvision.models.efficientnet_b0(weights=None)
    torch.save(ref.state_dict(), tmp_path / "b0.pth")
    loaded = EfficientNetBackbone("efficientnet_b0", str(tmp_path / "b0.pth"))
    torch.testing.assert_close(loaded.net[0][0].weight, ref.features[0][0].weight)
    policy_model = ParkformerModel(tiny_config(backbone="efficientnet_b0"))
    assert policy_model.lss.depth_head.in_channels == bb.out_channels


def test_bit_packed_gt_bev_equals_the_masks():
    """The dataset's bit-packed raster (B, r, c) gives the same BEV and memory as the env's (B, 5, r, c) masks."""
    from gym_parking.features import pack_bev

    model = ParkformerModel(tiny_config(perception="bev_gt")).eval()
    batch = synthetic_batch(2)
    packed = torch.from_numpy(pack_bev(batch[OBS_BEV].numpy()))
    assert packed.shape == batch[OBS_BEV].shape[:1] + batch[OBS_BEV].shape[2:]
    torch.testing.assert_close(model.resample_bev(packed), model.resample_bev(batch[OBS_BEV]))
    with torch.no_grad():
        torch.testing.assert_close(model.encode({**batch, OBS_BEV: packed})[0], model.encode(batch)[0])
