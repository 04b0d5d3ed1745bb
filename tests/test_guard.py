"""The test-time pedestrian guard (``pedestrian_guard="arc"``): the expert's arc test on the policy's controls."""

import numpy as np
import pytest
import torch

from gym_parking.features import MAX_PEDESTRIANS, OBS_PEDESTRIANS, OBS_STATE, PED_FEATURES, PED_HISTORY
from gym_parking.rig import BevSpec
from gym_parking.vehicle import VehicleParams
from lerobot_parkformer import ParkformerConfig, ParkformerPolicy
from lerobot_parkformer.guard import (
    FULL_BRAKE,
    arc_blocked,
    arc_hazards,
    guard_actions,
    guard_lookaheads,
    stopping_lengths,
)
from lerobot_parkformer.testing import observation, synthetic_batch, tiny_config


def _walker(x: float, y: float, vx: float = 0.0, vy: float = 0.0, batch: int = 1) -> np.ndarray:
    """(batch, K, H, 7) ego-frame history: one walker at (x, y) moving at (vx, vy) for the whole history."""
    peds = np.zeros((batch, MAX_PEDESTRIANS, PED_HISTORY, PED_FEATURES), dtype=np.float32)
    t = np.arange(PED_HISTORY - 1, -1, -1) * 0.1  # seconds before now, oldest first
    peds[:, 0, :, 0] = x - vx * t
    peds[:, 0, :, 1] = y - vy * t
    peds[:, 0, :, 2], peds[:, 0, :, 3] = vx, vy
    peds[:, 0, :, 6] = 1.0
    return peds


def test_arc_test_sees_a_walker_on_the_arc_in_the_gear_asked_for():
    ahead = _walker(4.0, 0.0, batch=2)
    # Forward, the car's arc runs into the walker standing 4 m ahead; reversing, it backs away from it.
    got = arc_hazards(ahead, np.zeros(2), np.zeros(2), np.array([False, True]))
    np.testing.assert_array_equal(got, [True, False])
    # A walker 4 m ahead and 3 m to the left (ego y is left) is passed by the straight arc and met on left lock;
    # mirrored to the right, left lock turns away from it.
    left, right = _walker(4.0, 3.0, batch=2), _walker(4.0, -3.0, batch=2)
    lock = np.array([0.0, 0.6])
    np.testing.assert_array_equal(arc_hazards(left, np.zeros(2), lock, np.zeros(2, bool)), [False, True])
    np.testing.assert_array_equal(arc_hazards(right, np.zeros(2), lock, np.zeros(2, bool)), [False, False])
    # Nobody present, or a walker far to the side: no hazard.
    assert not arc_hazards(np.zeros_like(ahead[:1]), np.zeros(1), np.zeros(1), np.array([False]))[0]
    assert not arc_hazards(_walker(0.0, 9.0), np.zeros(1), np.zeros(1), np.array([False]))[0]
    # Walkers are predicted at their velocity: 3 m to the left of the arc, one walking into it is a hazard, one
    # walking away is not.
    towards, away = _walker(5.0, 3.0, vy=-1.0), _walker(5.0, 3.0, vy=1.0)
    assert arc_hazards(towards, np.zeros(1), np.zeros(1), np.array([False]))[0]
    assert not arc_hazards(away, np.zeros(1), np.zeros(1), np.array([False]))[0]


def test_guard_brakes_only_where_a_walker_is_on_the_arc_and_the_car_would_move():
    peds = torch.from_numpy(np.concatenate([_walker(4.0, 0.0, batch=3), _walker(0.0, 9.0, batch=1)]))
    actions = torch.tensor(
        [
            [0.5, 0.2, 0.0],  # throttle towards the walker: held
            [FULL_BRAKE, -0.3, 0.0],  # already a full brake at a standstill: unchanged
            [0.5, 0.2, 1.0],  # throttle in reverse, away from it: unchanged
            [0.5, 0.2, 0.0],  # nobody on the arc: unchanged
        ]
    )
    speed, wheel = torch.zeros(4), torch.zeros(4)
    guarded, held = guard_actions(actions, peds, speed, wheel)
    assert held.tolist() == [True, False, False, False]
    assert guarded[0].tolist() == pytest.approx([FULL_BRAKE, 0.2, 0.0])  # the steer and gear are kept
    torch.testing.assert_close(guarded[1:], actions[1:])
    # A car still rolling towards the walker is held even when the network coasts (pedal 0).
    coast = torch.tensor([[0.0, 0.0, 0.0]])
    guarded, held = guard_actions(coast, peds[:1], torch.tensor([1.0]), torch.zeros(1))
    assert held.item() and guarded[0, 0].item() == FULL_BRAKE
    with pytest.raises(ValueError, match=r"\(B, 3\)"):
        guard_actions(actions[:, :2], peds, speed, wheel)


def test_policy_guard_option_validates_and_holds_selected_actions():
    with pytest.raises(ValueError, match="pedestrian_guard"):
        ParkformerConfig(pedestrian_guard="wall")
    with pytest.raises(ValueError, match="use_pedestrians"):
        tiny_config(pedestrian_guard="arc", use_pedestrians=False)
    torch.manual_seed(0)
    policy = ParkformerPolicy(tiny_config(pedestrian_guard="arc")).eval()
    obs = observation(synthetic_batch(6, seed=3))
    obs[OBS_STATE][:, 0] = 0.0  # standing cars; the state statistics below make the batch's state raw
    obs[OBS_STATE][:, 2] = 0.0
    obs[OBS_PEDESTRIANS] = torch.from_numpy(_walker(4.0, 0.0, batch=6))
    with pytest.raises(ValueError, match="pedestrian_guard"):  # the raw speed needs the state statistics
        policy.select_action(obs)
    policy._state_stats = (torch.zeros(4), torch.ones(4))
    policy.reset()
    chunk = policy.predict_action_chunk(obs)  # unguarded: what the network decodes
    policy.reset()
    action = policy.select_action(obs)
    forward = chunk[:, 0, 2] < 0.5
    assert (
        forward.any() and (~forward).any() and (chunk[forward, 0, 0] > FULL_BRAKE).any()
    )  # both cases occur
    # Every forward row is held at a full brake; reverse rows drive away from the walker and keep the decoding.
    assert (action[forward, 0] == FULL_BRAKE).all()
    torch.testing.assert_close(action[~forward], chunk[~forward, 0])
    torch.testing.assert_close(action[:, 1:], chunk[:, 0, 1:])


def test_arc_resume_pulls_a_car_the_guard_stopped_away_and_only_that_car():
    with pytest.raises(ValueError, match="n_action_steps=1"):
        tiny_config(pedestrian_guard="arc_resume", n_action_steps=2)
    torch.manual_seed(0)
    policy = ParkformerPolicy(tiny_config(pedestrian_guard="arc_resume")).eval()
    policy._state_stats = (torch.zeros(4), torch.ones(4))  # normalized state = raw state
    tok = policy.model.tokenizer
    with torch.no_grad():  # a network that always brakes: greedy decodes the full brake (-1, the lowest bin)
        policy.model.decoder.head.bias[tok.offsets[0]] += 100.0
    obs = observation(synthetic_batch(4, seed=3))
    obs[OBS_STATE][:, 2] = 0.0
    beside = torch.from_numpy(_walker(0.0, 1.3, batch=4))  # at the car's side: on the arc in either gear
    nobody = torch.zeros_like(beside)
    far, near = torch.tensor([6.0, 2.0, 0.0]), torch.tensor([0.5, 0.0, 0.0])
    obs["observation.goal"] = torch.stack([far, near, far, far])

    def step(speed: list[float], peds: torch.Tensor) -> torch.Tensor:
        obs[OBS_STATE][:, 0] = torch.tensor(speed)
        obs[OBS_PEDESTRIANS] = peds
        return policy.select_action(obs)

    policy.reset()
    # Rows 0, 1, 3 roll towards a walker and are held (marked); row 2 rolls with nobody about.
    first = step([1.0, 1.0, 1.0, 1.0], torch.stack([beside[0], beside[1], nobody[2], beside[3]]))
    assert (first[:, 0] == FULL_BRAKE).all()
    assert policy._guard_marked.tolist() == [True, True, False, True]
    # Standing, the walker gone from rows 0-2: row 0 is pulled away from the throttle bins; row 1 stands inside
    # 1 m of its slot centre and is left alone; row 2 was never held; row 3's walker is still there.
    second = step([0.0, 0.0, 0.0, 0.0], torch.stack([nobody[0], nobody[1], nobody[2], beside[3]]))
    assert second[0, 0] > 0.0
    assert second[1:, 0].tolist() == [FULL_BRAKE] * 3
    assert policy._guard_marked.tolist() == [True, True, False, True]
    # Once row 0 moves at the resume speed its mark clears and the network drives it again (it brakes).
    third = step([0.5, 0.0, 0.0, 0.0], nobody)
    assert policy._guard_marked.tolist() == [False, True, False, True]
    assert third[0, 0] == FULL_BRAKE
    policy.reset()
    assert policy._guard_marked is None


def test_unstall_pulls_away_a_car_that_stood_n_steps_without_a_hold():
    with pytest.raises(ValueError, match="arc_resume"):
        tiny_config(pedestrian_guard="arc", pedestrian_guard_unstall_steps=3)
    with pytest.raises(ValueError, match="unstall_steps must be >= 0"):
        tiny_config(pedestrian_guard="arc_resume", pedestrian_guard_unstall_steps=-1)
    torch.manual_seed(0)
    policy = ParkformerPolicy(
        tiny_config(pedestrian_guard="arc_resume", pedestrian_guard_unstall_steps=3)
    ).eval()
    policy._state_stats = (torch.zeros(4), torch.ones(4))  # normalized state = raw state
    tok = policy.model.tokenizer
    with torch.no_grad():  # a network that always brakes: it stands for good unless something pulls it away
        policy.model.decoder.head.bias[tok.offsets[0]] += 100.0
    obs = observation(synthetic_batch(3, seed=3))
    obs[OBS_STATE][:, 2] = 0.0
    far, near = torch.tensor([6.0, 2.0, 0.0]), torch.tensor([0.5, 0.0, 0.0])
    obs["observation.goal"] = torch.stack([far, near, far])
    beside = torch.from_numpy(_walker(0.0, 1.3, batch=3))
    nobody = torch.zeros_like(beside)
    # Row 0 stands with nobody about; row 1 stands in its slot; row 2 stands with a walker at its side.
    obs[OBS_PEDESTRIANS] = torch.stack([nobody[0], nobody[1], beside[2]])
    obs[OBS_STATE][:, 0] = 0.0
    policy.reset()
    pedals = [policy.select_action(obs)[:, 0].tolist() for _ in range(4)]
    # Steps 1-2: everyone brakes, as the network decodes. Step 3 (the third standing step): row 0 is pulled away;
    # row 1 is inside the goal radius; row 2's walker keeps its arc blocked (the forced action is held again).
    assert pedals[0] == pedals[1] == [FULL_BRAKE] * 3
    assert pedals[2][0] > 0.0 and pedals[2][1:] == [FULL_BRAKE] * 2
    assert pedals[3][0] > 0.0  # still standing: pulled again
    assert policy._standing_steps.tolist() == [4, 4, 4]
    obs[OBS_STATE][0, 0] = 0.5  # row 0 moves: its count starts again and the network drives it (it brakes)
    assert policy.select_action(obs)[0, 0] == FULL_BRAKE
    assert policy._standing_steps.tolist() == [0, 5, 5]
    policy.reset()
    assert policy._standing_steps is None


def _boxes_raster(spec, boxes: list[tuple[float, float, float, float]], batch: int = 1) -> np.ndarray:
    """(batch, rows, cols) bool: cells whose centre lies in an axis-aligned ego-frame box (x0, x1, y0, y1)."""
    xs, ys = spec.cell_centres()
    grid = np.zeros((len(xs), len(ys)), dtype=bool)
    for x0, x1, y0, y1 in boxes:
        grid |= ((xs >= x0) & (xs <= x1))[:, None] & ((ys >= y0) & (ys <= y1))[None, :]
    return np.repeat(grid[None], batch, axis=0)


def test_pullaway_check_finds_a_parked_car_on_the_swept_arc_only():
    from gym_parking.features import BEV_GT_SPEC

    spec, car = BEV_GT_SPEC, VehicleParams()
    xs, ys = spec.cell_centres()
    front = car.length / 2.0
    # A parked car whose rear is 1.0 m past the front bumper, straight ahead.
    ahead = _boxes_raster(spec, [(front + 1.0, front + 5.0, -1.0, 1.0)], batch=2)
    got = arc_blocked(ahead, xs, ys, np.zeros(2), np.array([False, True]), 1.5, 0.1)
    np.testing.assert_array_equal(got, [True, False])  # forward sweeps into it, reverse backs away
    # 1.5 m of arc does not reach a car 2.0 m ahead; 2.5 m does.
    farther = _boxes_raster(spec, [(front + 2.0, front + 6.0, -1.0, 1.0)])
    assert not arc_blocked(farther, xs, ys, np.zeros(1), np.array([False]), 1.5, 0.1)[0]
    assert arc_blocked(farther, xs, ys, np.zeros(1), np.array([False]), 2.5, 0.1)[0]
    # A neighbour 0.6 m beside the car, as in a lot slot: a straight pull-away passes it, full left lock
    # (ego y is left) swings the front into one on the left, and turns away from one on the right.
    side = car.width / 2.0 + 0.6
    left = _boxes_raster(spec, [(-2.0, 2.5, side, side + 1.8)])
    right = _boxes_raster(spec, [(-2.0, 2.5, -side - 1.8, -side)])
    lock = np.array([car.max_steer])
    assert not arc_blocked(left, xs, ys, np.zeros(1), np.array([False]), 1.5, 0.1)[0]
    assert arc_blocked(left, xs, ys, lock, np.array([False]), 1.5, 0.1)[0]
    assert not arc_blocked(right, xs, ys, lock, np.array([False]), 1.5, 0.1)[0]
    # The pose the car stands at is not checked: a neighbour already within the margin does not pin it.
    touching = _boxes_raster(spec, [(-2.0, 2.0, car.width / 2.0 + 0.05, car.width / 2.0 + 2.0)])
    assert not arc_blocked(touching, xs, ys, np.zeros(1), np.array([True]), 1.5, 0.0)[0]
    with pytest.raises(ValueError, match="occupied must be"):
        arc_blocked(ahead[:, :10], xs, ys, np.zeros(2), np.zeros(2, bool), 1.5, 0.1)


def test_pullaway_check_leaves_a_stalled_car_facing_a_parked_car_standing():
    from gym_parking.rig import BEV_CLASSES

    with pytest.raises(ValueError, match="arc_resume"):
        tiny_config(pedestrian_guard="arc", pedestrian_guard_pullaway_check_m=1.5)
    with pytest.raises(ValueError, match="bev_gt"):
        tiny_config(pedestrian_guard="arc_resume", pedestrian_guard_pullaway_check_m=1.5)
    with pytest.raises(ValueError, match="finite and >= 0"):
        tiny_config(pedestrian_guard="arc_resume", perception="bev_gt", pedestrian_guard_pullaway_margin_m=-1)
    torch.manual_seed(0)
    cfg = tiny_config(
        perception="bev_gt",
        pedestrian_guard="arc_resume",
        pedestrian_guard_unstall_steps=2,
        pedestrian_guard_pullaway_check_m=1.5,
    )
    policy = ParkformerPolicy(cfg).eval()
    policy._state_stats = (torch.zeros(4), torch.ones(4))  # normalized state = raw state
    tok = policy.model.tokenizer
    with torch.no_grad():  # a network that always brakes, and pulls away forwards when forced
        policy.model.decoder.head.bias[tok.offsets[0]] += 100.0
        policy.model.decoder.head.bias[tok.offsets[2]] += 100.0
    obs = observation(synthetic_batch(2, seed=3))
    obs[OBS_STATE][:, 0] = 0.0
    obs[OBS_STATE][:, 2] = 0.0  # wheels straight
    obs["observation.goal"] = torch.tensor([[6.0, 4.0, 0.0], [6.0, 4.0, 0.0]])
    obs[OBS_PEDESTRIANS] = torch.zeros(2, MAX_PEDESTRIANS, PED_HISTORY, PED_FEATURES)
    # Row 0: a parked car 1 m past the front bumper; row 1: the same car 4 m further on.
    spec = cfg.bev_spec
    bev = torch.zeros(2, len(BEV_CLASSES), *spec.shape)
    front = VehicleParams().length / 2.0
    bev[0, BEV_CLASSES.index("vehicle")] = torch.from_numpy(
        _boxes_raster(spec, [(front + 1.0, 9.0, -1, 1)])[0]
    )
    bev[1, BEV_CLASSES.index("vehicle")] = torch.from_numpy(
        _boxes_raster(spec, [(front + 5.0, 9.0, -1, 1)])[0]
    )
    obs["observation.bev"] = bev
    policy.reset()
    pedals = [policy.select_action(obs)[:, 0].tolist() for _ in range(3)]
    assert pedals[0] == [FULL_BRAKE, FULL_BRAKE]
    # The second standing step calls for the breaker: row 1 is pulled away, row 0 would drive into the car.
    assert pedals[1][0] == FULL_BRAKE and pedals[1][1] > 0.0
    assert pedals[2][0] == FULL_BRAKE and pedals[2][1] > 0.0
    # Without the check the same policy pulls both away.
    policy.config.pedestrian_guard_pullaway_check_m = 0.0
    policy.reset()
    pedals = [policy.select_action(obs)[:, 0].tolist() for _ in range(2)]
    assert pedals[1][0] > 0.0 and pedals[1][1] > 0.0


def test_arc_hazard_input_starts_as_the_network_without_it_and_reads_the_arc_test():
    with pytest.raises(ValueError, match="use_pedestrians"):
        tiny_config(arc_hazard_input=True, use_pedestrians=False)
    torch.manual_seed(0)
    plain = ParkformerPolicy(tiny_config()).eval()
    hazard = ParkformerPolicy(tiny_config(arc_hazard_input=True)).eval()
    # A checkpoint without the input loads with its key missing (lerobot loads non-strictly): zero-initialised.
    missing = hazard.load_state_dict(plain.state_dict(), strict=False).missing_keys
    assert missing == ["model.hazard_embed.weight"]
    obs = observation(synthetic_batch(4, seed=3))
    obs[OBS_STATE][:, 0] = 0.0  # standing cars, straight wheels (the stats below make the state raw)
    obs[OBS_STATE][:, 2] = 0.0
    ahead, nobody = torch.from_numpy(_walker(4.0, 0.0, batch=4)), torch.zeros(4, MAX_PEDESTRIANS, 10, 7)
    obs[OBS_PEDESTRIANS] = torch.stack([ahead[0], ahead[1], nobody[2], nobody[3]])
    with pytest.raises(ValueError, match="arc_hazard_input"):  # the raw speed needs the state statistics
        hazard.encode(obs)
    hazard._state_stats = (torch.zeros(4), torch.ones(4))
    # Forward meets the walker 4 m ahead, reverse backs away from it; nobody about: no hazard.
    assert hazard.arc_hazard(obs).tolist() == [[1.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 0.0]]
    with pytest.raises(ValueError, match="arc_hazard"):  # the bare model cannot compute it
        hazard.model.encode(obs)
    torch.testing.assert_close(hazard.encode(obs)[0], plain.encode(obs)[0])
    # Once the map is non-zero, rows with a hazard change and rows without one do not.
    with torch.no_grad():
        hazard.model.hazard_embed.weight.normal_()
    diff = (hazard.encode(obs)[0] - plain.encode(obs)[0]).abs().flatten(1).amax(dim=1)
    assert (diff[:2] > 1e-3).all() and (diff[2:] < 1e-6).all()
    # Training computes it too: the loss backpropagates into the map.
    hazard.train()
    hazard._state_stats = (torch.zeros(4), torch.ones(4))
    batch = synthetic_batch(4, seed=3)
    batch[OBS_STATE][:, 0] = 0.0
    batch[OBS_PEDESTRIANS] = obs[OBS_PEDESTRIANS]
    loss, _ = hazard.forward(batch)
    loss.backward()
    assert hazard.model.hazard_embed.weight.grad.abs().sum() > 0


def test_arc_hazard_lr_scale_gives_the_map_its_own_optimizer_group():
    with pytest.raises(ValueError, match="arc_hazard_lr_scale"):
        tiny_config(arc_hazard_lr_scale=30.0)  # without the input there is no map to scale
    with pytest.raises(ValueError, match="arc_hazard_lr_scale"):
        tiny_config(arc_hazard_input=True, arc_hazard_lr_scale=0.0)
    plain = ParkformerPolicy(tiny_config(arc_hazard_input=True))
    assert len(list(plain.get_optim_params())) == len(list(plain.parameters()))  # one group, as before
    policy = ParkformerPolicy(tiny_config(arc_hazard_input=True, arc_hazard_lr_scale=30.0, optimizer_lr=1e-4))
    rest, hazard = policy.get_optim_params()
    assert hazard["params"] == [policy.model.hazard_embed.weight] and hazard["lr"] == pytest.approx(3e-3)
    assert "lr" not in rest and len(rest["params"]) == len(list(policy.parameters())) - 1
    optimizer = policy.config.get_optimizer_preset().build(policy.get_optim_params())
    assert [g["lr"] for g in optimizer.param_groups] == pytest.approx([1e-4, 3e-3])


def test_stopping_lengths_and_per_car_arc_lengths():
    from gym_parking.features import BEV_GT_SPEC

    car = VehicleParams()
    # |v| t + v^2 / (2 max_brake) + extra, whichever way the car moves.
    got = stopping_lengths(np.array([0.0, 2.0, -2.0]), 0.1, 0.1, car)
    np.testing.assert_allclose(
        got, [0.1, 0.2 + 4.0 / (2 * car.max_brake) + 0.1, 0.2 + 4.0 / (2 * car.max_brake) + 0.1]
    )
    # A pedal along the motion adds the speed it gains over the reaction time before the brake; none at 0.
    push = stopping_lengths(np.array([2.0, 2.0]), 0.1, 0.1, car, throttle=np.array([1.0, 0.0]))
    v1 = 2.0 + car.max_accel * 0.1
    np.testing.assert_allclose(push, [(2.0 + v1) / 2 * 0.1 + v1**2 / (2 * car.max_brake) + 0.1, got[1]])
    with pytest.raises(ValueError, match="throttle"):
        stopping_lengths(np.zeros(2), 0.1, 0.1, car, throttle=np.zeros(3))
    xs, ys = BEV_GT_SPEC.cell_centres()
    ahead = _boxes_raster(BEV_GT_SPEC, [(car.length / 2.0 + 1.0, car.length / 2.0 + 5.0, -1.0, 1.0)], batch=3)
    # One length each: 0.5 m stops short of the car 1.0 m ahead, 1.5 m reaches it; an arc shorter than one step
    # checks nothing.
    got = arc_blocked(
        ahead, xs, ys, np.zeros(3), np.zeros(3, bool), np.array([0.5, 1.5, 0.01]), 0.1, step=0.05
    )
    np.testing.assert_array_equal(got, [False, True, False])


def _full_throttle_forward_policy(cfg: ParkformerConfig) -> ParkformerPolicy:
    """A seeded tiny policy whose network always asks for full throttle in forward gear."""
    torch.manual_seed(0)
    policy = ParkformerPolicy(cfg).eval()
    tok = policy.model.tokenizer
    _, hi = tok.id_range(0)
    with torch.no_grad():
        policy.model.decoder.head.bias[hi - 1] += 100.0
        policy.model.decoder.head.bias[tok.offsets[2]] += 100.0
    return policy


def _cars_ahead_bev(spec: BevSpec, gaps: list[float]) -> torch.Tensor:
    """(B, classes, rows, cols) GT BEV masks with, in row b, a parked car (a 2 m wide box to 9 m) ``gaps[b]`` m past
    the ego's front bumper; every other channel empty."""
    from gym_parking.rig import BEV_CLASSES

    front = VehicleParams().length / 2.0
    bev = torch.zeros(len(gaps), len(BEV_CLASSES), *spec.shape)
    for row, gap in enumerate(gaps):
        box = _boxes_raster(spec, [(front + gap, 9.0, -1, 1)])[0]
        bev[row, BEV_CLASSES.index("vehicle")] = torch.from_numpy(box)
    return bev


def _first_action_with_raw_state(policy: ParkformerPolicy, obs: dict, rule: str) -> torch.Tensor:
    """The first selected control (B, 3) of ``policy`` on ``obs``, after checking that ``rule`` refuses to act
    without the state statistics (it reads raw speeds); the statistics are then set so that normalized = raw."""
    policy.reset()
    with pytest.raises(ValueError, match=rule):
        policy.select_action(obs)
    policy._state_stats = (torch.zeros(4), torch.ones(4))
    policy.reset()
    return policy.select_action(obs)


def test_obstacle_brake_stops_a_car_whose_stopping_arc_meets_a_parked_car():
    with pytest.raises(ValueError, match="bev_gt"):
        tiny_config(obstacle_brake=True)
    with pytest.raises(ValueError, match="finite and >= 0"):
        tiny_config(perception="bev_gt", obstacle_brake=True, obstacle_brake_margin_m=-0.1)
    cfg = tiny_config(perception="bev_gt", obstacle_brake=True)
    policy = _full_throttle_forward_policy(cfg)
    tok = policy.model.tokenizer
    obs = observation(synthetic_batch(4, seed=5))
    # Rows: 2 m/s forward towards a car 0.3 m past the bumper (its first cell centre 0.46 m past it, on this
    # 0.625 m grid); the same with the car 3 m past it; reversing at 1 m/s away from a car 0.3 m ahead; standing
    # 0.3 m behind one.
    obs[OBS_STATE][:, 0] = torch.tensor([2.0, 2.0, -1.0, 0.0])
    obs[OBS_STATE][:, 2] = 0.0  # wheels straight
    obs["observation.bev"] = _cars_ahead_bev(cfg.bev_spec, [0.3, 3.0, 0.3, 0.3])
    pedals = _first_action_with_raw_state(policy, obs, "obstacle_brake")[:, 0]
    full = float(tok.axis_values(0)[-1])
    # The moving car's 0.7 m stopping arc (0.2 + 0.4 + 0.1, its outline inflated by 0.1 m) meets the near car; the
    # others drive on (the standing car's look-ahead is obstacle_brake_extra_m, 0.1 m).
    assert pedals.tolist() == [FULL_BRAKE, full, full, full]
    policy.config.obstacle_brake_extra_m = 1.0  # a look-ahead that reaches the car from the standstill
    assert policy.select_action(obs)[:, 0].tolist() == [FULL_BRAKE, full, full, FULL_BRAKE]
    policy.config.obstacle_brake = False
    assert policy.select_action(obs)[:, 0].tolist() == [full] * 4


def test_obstacle_slow_speed_caps_the_pedal_by_the_trackers_law_near_an_obstacle():
    from gym_parking.expert.controller import TrackerConfig
    from gym_parking.features import OBS_GOAL

    with pytest.raises(ValueError, match="bev_gt"):
        tiny_config(obstacle_slow_speed=1.0)
    with pytest.raises(ValueError, match="obstacle_slow_lookahead_m"):
        tiny_config(perception="bev_gt", obstacle_slow_speed=1.0, obstacle_slow_lookahead_m=0.0)
    with pytest.raises(ValueError, match="obstacle_slow_speed"):
        tiny_config(perception="bev_gt", obstacle_slow_speed=float("nan"))
    cfg = tiny_config(perception="bev_gt", obstacle_slow_speed=1.0)
    policy = _full_throttle_forward_policy(cfg)
    full = float(policy.model.tokenizer.axis_values(0)[-1])
    obs = observation(synthetic_batch(5, seed=5))
    # Rows: 2 m/s forward towards a car 1.0 m past the bumper (inside the 2 m look-ahead); 0.6 m/s towards it;
    # 2 m/s with it 4 m past the bumper (outside); reversing at 2 m/s away from it; standing 1.0 m behind it
    # (pulling away in the decoded forward gear).
    obs[OBS_STATE][:, 0] = torch.tensor([2.0, 0.6, 2.0, -2.0, 0.0])
    obs[OBS_STATE][:, 2] = 0.0  # wheels straight
    obs["observation.bev"] = _cars_ahead_bev(cfg.bev_spec, [1.0, 1.0, 4.0, 1.0, 1.0])
    action = _first_action_with_raw_state(policy, obs, "obstacle_slow_speed")
    car, gain = VehicleParams(), TrackerConfig().speed_gain
    # 2 m/s over the limit: a brake of gain x 1 m/s; 0.6 m/s under it: a throttle of gain x 0.4 m/s; standing:
    # the law's throttle from 0 (gain x 1 m/s = 2.5 m/s^2, a full throttle: the full decoded pedal is kept).
    expected = [
        -gain * 1.0 / car.max_brake,
        gain * 0.4 / car.max_accel,
        full,
        full,
        min(full, gain / car.max_accel),
    ]
    np.testing.assert_allclose(action[:, 0].numpy(), expected, rtol=1e-6)
    # Within obstacle_slow_goal_radius_m of the slot centre the limit is off: row 0 has the slot (the goal input,
    # in the ego frame) 1.1 m away and drives on at full throttle; row 1, 2.1 m away, is still limited.
    policy.config.obstacle_slow_goal_radius_m = 1.5
    obs[OBS_GOAL] = torch.tensor(
        [[1.0, 0.5, 0.0], [-2.0, 0.5, 0.0], [1.0, 0.0, 0.0], [0.5, 0.5, 0.0], [1.0, 1.0, 0.0]]
    )
    policy.reset()
    near_slot = policy.select_action(obs)
    np.testing.assert_allclose(near_slot[:, 0].numpy(), [full, expected[1]] + [full] * 3, rtol=1e-6)
    with pytest.raises(ValueError, match="obstacle_slow_goal_radius_m"):
        tiny_config(perception="bev_gt", obstacle_slow_speed=1.0, obstacle_slow_goal_radius_m=-1.0)
    policy.config.obstacle_slow_speed = 0.0
    policy.config.obstacle_slow_goal_radius_m = 0.0
    policy.reset()
    unslowed = policy.select_action(obs)
    assert unslowed[:, 0].tolist() == [full] * 5
    torch.testing.assert_close(unslowed[:, 1:], action[:, 1:])  # the steer and gear are the network's


def test_park_hold_brakes_a_slow_car_inside_its_box_about_the_slot_centre():
    import math

    from gym_parking.features import OBS_GOAL

    with pytest.raises(ValueError, match="park_hold_radius_m"):
        tiny_config(park_hold=True, park_hold_radius_m=0.0)
    with pytest.raises(ValueError, match="finite and > 0"):
        tiny_config(park_hold=True, park_hold_yaw_deg=float("nan"))
    policy = _full_throttle_forward_policy(tiny_config(park_hold=True))
    tok = policy.model.tokenizer
    obs = observation(synthetic_batch(6, seed=7))
    # Rows (goal = the slot in the ego frame): parked (0.2 m off, 0.3 deg, standing); the same rolling at
    # 0.4 m/s; the same at 1 m/s (too fast); 0.4 m off (outside the radius); 1 deg off (outside the yaw); a car
    # the other way round in the slot (180.3 deg: either way round counts).
    goal = torch.tensor(
        [
            [0.2, 0.0, math.radians(0.3)],
            [0.0, 0.2, math.radians(-0.3)],
            [0.2, 0.0, 0.0],
            [0.3, 0.27, 0.0],
            [0.1, 0.0, math.radians(1.0)],
            [-0.1, 0.1, math.radians(180.3)],
        ]
    )
    obs[OBS_GOAL] = goal
    obs[OBS_STATE][:, 0] = torch.tensor([0.0, 0.4, 1.0, 0.0, 0.0, -0.2])
    action = _first_action_with_raw_state(policy, obs, "park_hold")
    full = float(tok.axis_values(0)[-1])
    assert action[:, 0].tolist() == [FULL_BRAKE, FULL_BRAKE, full, full, full, FULL_BRAKE]
    policy.config.park_hold = False
    policy.reset()
    torch.testing.assert_close(policy.select_action(obs)[:, 1:], action[:, 1:])  # the steer and gear are kept
    assert policy.select_action(obs)[:, 0].tolist() == [full] * 6


def test_late_park_hold_loosens_its_heading_bound_from_its_step_on_and_reset_restarts_the_count():
    import math

    from gym_parking.features import OBS_GOAL

    with pytest.raises(ValueError, match="park_hold_late_steps"):
        tiny_config(park_hold=True, park_hold_late_steps=-1)
    with pytest.raises(ValueError, match="park_hold_late_yaw_deg"):
        tiny_config(park_hold=True, park_hold_late_steps=3, park_hold_late_yaw_deg=0.4)  # below the 0.5 deg
    cfg = tiny_config(park_hold=True, park_hold_late_steps=3, park_hold_late_yaw_deg=1.5)
    policy = _full_throttle_forward_policy(cfg)
    policy._state_stats = (torch.zeros(4), torch.ones(4))  # normalized state = raw state
    full = float(policy.model.tokenizer.axis_values(0)[-1])
    obs = observation(synthetic_batch(3, seed=8))
    # Rows: standing 0.1 m from the slot centre at 1 deg (inside the late bound only), at 0.3 deg (inside both), at
    # 2 deg (inside neither).
    obs[OBS_GOAL] = torch.tensor(
        [[0.1, 0.0, math.radians(1.0)], [0.1, 0.0, math.radians(0.3)], [0.1, 0.0, math.radians(2.0)]]
    )
    obs[OBS_STATE][:, 0] = 0.0
    for _ in range(2):  # and again after a reset
        policy.reset()
        pedals = [policy.select_action(obs)[:, 0].tolist() for _ in range(5)]
        assert pedals[:3] == [[full, FULL_BRAKE, full]] * 3  # steps 0-2: the 0.5 deg bound
        assert pedals[3:] == [[FULL_BRAKE, FULL_BRAKE, full]] * 2  # from step 3 on: 1.5 deg
    policy.config.park_hold_late_steps = 0  # off: the 0.5 deg bound throughout
    policy.reset()
    assert [policy.select_action(obs)[:, 0].tolist() for _ in range(5)] == [[full, FULL_BRAKE, full]] * 5


def test_pedal_aware_obstacle_brake_counts_the_speed_a_throttle_along_the_motion_adds():
    from gym_parking.rig import BEV_CLASSES

    # A reaction time of 1 s makes the difference larger than the tiny config's 0.625 m cells: at 2 m/s the plain
    # look-ahead is 2 + 0.4 + 0.1 = 2.5 m; under full throttle (2.5 m/s^2 for 1 s) it is 3.25 + 2.025 + 0.1 m.
    cfg = tiny_config(perception="bev_gt", obstacle_brake=True, obstacle_brake_reaction_s=1.0)
    policy = _full_throttle_forward_policy(cfg)
    tok = policy.model.tokenizer
    obs = observation(synthetic_batch(2, seed=5))
    # Both cars roll forward at 2 m/s towards a car 4 m past the bumper; the first in forward gear (the throttle
    # pushes it on), the second still in reverse gear (the throttle slows it).
    obs[OBS_STATE][:, 0] = 2.0
    obs[OBS_STATE][:, 2] = 0.0
    obs[OBS_STATE][:, 3] = torch.tensor([0.0, 1.0])
    spec, front = cfg.bev_spec, VehicleParams().length / 2.0
    bev = torch.zeros(2, len(BEV_CLASSES), *spec.shape)
    bev[:, BEV_CLASSES.index("vehicle")] = torch.from_numpy(
        _boxes_raster(spec, [(front + 4.0, 9.0, -1, 1)])[0]
    )
    obs["observation.bev"] = bev
    policy._state_stats = (torch.zeros(4), torch.ones(4))  # normalized state = raw state
    full = float(tok.axis_values(0)[-1])
    policy.reset()
    assert policy.select_action(obs)[:, 0].tolist() == [full, full]
    policy.config.obstacle_brake_pedal_aware = True
    policy.reset()
    assert policy.select_action(obs)[:, 0].tolist() == [FULL_BRAKE, full]


def test_guard_lookahead_is_l_m_plus_the_stopping_length_and_frees_a_car_from_a_far_walker():
    # The look-ahead: L m standing; at 2 m/s L + 0.2 (one 0.1 s step) + 0.4 (2^2 / (2 x 5 m/s^2)); never past 6 m.
    got = guard_lookaheads(np.array([0.0, -2.0, 2.0]), 2.0)
    np.testing.assert_allclose(got, [2.0, 2.6, 2.6])
    assert guard_lookaheads(np.array([2.0]), 5.9)[0] == pytest.approx(6.0)
    for bad in (0.0, float("nan")):
        with pytest.raises(ValueError, match="base_m"):
            guard_lookaheads(np.zeros(1), bad)
    # A walker standing 6 m ahead of the centre is on the expert's 6 m arc and beyond a 2 m one (the bumper is
    # 2.35 m ahead of the centre: a 2 m arc takes it to 4.35 m, 1.65 m short of the walker).
    far = _walker(6.0, 0.0, batch=2)
    standing = np.zeros(2)
    assert arc_hazards(far, standing, standing, np.zeros(2, bool)).tolist() == [True, True]
    short = arc_hazards(far, standing, standing, np.zeros(2, bool), lookahead=np.array([6.0, 2.0]))
    assert short.tolist() == [True, False]
    with pytest.raises(ValueError, match="lookahead"):
        arc_hazards(far, standing, standing, np.zeros(2, bool), lookahead=np.array([2.0]))
    with pytest.raises(ValueError, match="lookahead"):
        arc_hazards(far, standing, standing, np.zeros(2, bool), lookahead=np.array([2.0, 0.0]))
    # The policy option: the standing, full-throttle car is held by the 6 m test and let go by the 2 m one.
    with pytest.raises(ValueError, match="finite and >= 0"):
        tiny_config(pedestrian_guard="arc", pedestrian_guard_lookahead_m=-1.0)
    with pytest.raises(ValueError, match="pedestrian_guard='none'"):
        tiny_config(pedestrian_guard_lookahead_m=2.0)
    policy = _full_throttle_forward_policy(tiny_config(pedestrian_guard="arc"))
    full = float(policy.model.tokenizer.axis_values(0)[-1])
    obs = observation(synthetic_batch(2, seed=3))
    obs[OBS_STATE][:, 0] = 0.0  # standing, wheels straight
    obs[OBS_STATE][:, 2] = 0.0
    obs[OBS_PEDESTRIANS] = torch.from_numpy(far)
    policy._state_stats = (torch.zeros(4), torch.ones(4))  # normalized state = raw state
    policy.reset()
    assert policy.select_action(obs)[:, 0].tolist() == [FULL_BRAKE, FULL_BRAKE]
    policy.config.pedestrian_guard_lookahead_m = 2.0
    policy.reset()
    assert policy.select_action(obs)[:, 0].tolist() == [full, full]
    # Rolling at 2 m/s the look-ahead grows to 2.6 m: the walker is 1.1 m past its end and the car drives on;
    # at 4 m/s (2 + 0.4 + 1.6 = 4 m of arc) the walker is on it again.
    obs[OBS_STATE][:, 0] = torch.tensor([2.0, 4.0])
    policy.reset()
    assert policy.select_action(obs)[:, 0].tolist() == [full, FULL_BRAKE]
