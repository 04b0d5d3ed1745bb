"""Configuration of the ParkFormer policy (LeRobot policy type ``parkformer``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from lerobot.configs import NormalizationMode, PreTrainedConfig
from lerobot.optim import AdamWConfig
from lerobot.optim.schedulers import CosineAnnealingWithWarmupSchedulerConfig

from gym_parking.action_bins import DEFAULT_ACTION_BINS, ActionBins
from gym_parking.env import TASK_DESCRIPTIONS
from gym_parking.features import (
    OBS_BEV,
    OBS_GOAL,
    OBS_IMAGE_PREFIX,
    OBS_PEDESTRIANS,
    OBS_STATE,
)
from gym_parking.rig import CAMERA_NAMES, BevSpec

PERCEPTIONS = ("cameras", "bev_gt")
GOAL_FUSIONS = ("cross_attention", "concat")
BACKBONES = ("compact", "efficientnet_b0", "efficientnet_b2", "efficientnet_b4")
DECODINGS = ("greedy", "sample", "pedal_mass", "sample_standing", "steer_mean")
PEDESTRIAN_GUARDS = ("none", "arc", "arc_resume")
"""Values of ``ParkformerConfig.pedestrian_guard``: off, the expert's arc test, or the arc test with a resume
(:mod:`lerobot_parkformer.guard`)."""


@PreTrainedConfig.register_subclass("parkformer")
@dataclass
class ParkformerConfig(PreTrainedConfig):
    """Configuration of ParkFormer (transformer-based end-to-end parking with pedestrian and goal reasoning).

    The defaults are the CPU-sized model (64 x 64 BEV at 0.3125 m, d_model 128 + 32, 2 + 2 transformer layers)
    that runs closed loop at 10 Hz on two CPU threads. The paper-sized model is ``configs/parkformer_paper.json``:
    200 x 200 BEV at 0.1 m, 48 depth bins, d_model 256 + 64, 4 + 4 layers, 8 heads.

    Inputs (see :mod:`gym_parking.features`): four cameras ``observation.images.*`` (or ``observation.bev`` with
    ``perception="bev_gt"``), ``observation.state`` (4,), ``observation.goal`` (3,), ``observation.pedestrians``
    (K, H, 7); training-only targets ``observation.pedestrians_future``, ``observation.depth``,
    ``observation.bev``. Output: ``action`` (3,) = [throttle_brake, steer, reverse], predicted as tokens over
    ``n_future_steps`` steps.

    Normalization: images stay in [0, 1] (IDENTITY; the backbone centres them with fixed constants),
    ``observation.state`` is MEAN_STD, and every other observation (goal, pedestrians, BEV, depth) is left as is
    because its geometry matters: the model divides metres by fixed constants (``goal_scale_m``,
    ``ped_pos_scale`` ...) instead. Actions are IDENTITY: they are tokenized over the dataset's bins.
    """

    # --- Chunking -----------------------------------------------------------------------------------------
    n_obs_steps: int = 1
    n_future_steps: int = 4
    """T + 1: control steps predicted per call (E2E Parking: 4). The batch's ``action`` is (B, n_future_steps, 3)."""
    n_action_steps: int = 1
    """Steps executed from one prediction before predicting again (1 = execute the first step, as E2E Parking)."""
    steer_lead_steps: int = 0
    """Exploratory, not in the paper (session 58), test time only: each executed step takes its steer from the
    decoded step this many steps later (pedal and gear stay the step's own). Session 58's traces of slot 5's lane
    end had the network swing from one lock to the other 0.2 s after the expert while its predicted chunk already
    turned: the step three ahead steered -0.01 where the executed one steered -0.75. Decodes ``steer_lead_steps``
    more steps per call; needs ``n_action_steps + steer_lead_steps <= n_future_steps``. The pedestrian guard's
    resume decodes its pull-away as without it. 0: off. Measured (session 58, docs/benchmark.md): 1 and 2 steps on
    the shipped stack's street park no more (pooled 17 runs won, 21 lost; 22 / 36) and less squarely; it stays off."""

    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "VISUAL": NormalizationMode.IDENTITY,
            "STATE": NormalizationMode.MEAN_STD,
            "ACTION": NormalizationMode.IDENTITY,
        }
    )
    normalized_observation_keys: list[str] = field(default_factory=lambda: [OBS_STATE])
    """The only observation keys the preprocessor normalizes (with the STATE mode); the rest keep their units."""

    # --- Perception ---------------------------------------------------------------------------------------
    perception: str = "cameras"
    """"cameras": LSS from the surround cameras (the paper). "bev_gt": the recorded ground-truth BEV raster
    ``observation.bev`` replaces the camera BEV (perception upper bound / fast CPU path)."""
    camera_names: list[str] = field(default_factory=lambda: list(CAMERA_NAMES))
    backbone: str = "compact"
    """"compact" (from scratch) or a torchvision EfficientNet (the paper: pretrained efficientnet_b4)."""
    backbone_channels: list[int] = field(default_factory=lambda: [16, 32, 64])
    """Stage widths of the compact backbone (strides 2, 4, 8)."""
    backbone_blocks: list[int] = field(default_factory=lambda: [0, 1])
    """Residual blocks after the stride-4 and stride-8 stages of the compact backbone."""
    backbone_weights_path: str | None = None
    """Optional torchvision state_dict file for an EfficientNet backbone (nothing is downloaded)."""
    depth_bins: int = 48
    depth_min: float = 0.5
    depth_max: float = 12.5
    """Depth bins: ``depth_bins`` uniform bins over [depth_min, depth_max) m (E2E Parking: 48 over 0.5-12.5)."""
    lift_channels: int = 32
    """Context channels lifted per frustum point (the BEV feature map's channels)."""
    lift_z_min: float = -1.0
    lift_z_max: float = 3.0
    """Frustum points outside this ego-frame height band (m) are dropped (below the ground / above the scene)."""
    bev_x_min: float = -10.0
    bev_x_max: float = 10.0
    bev_y_min: float = -10.0
    bev_y_max: float = 10.0
    bev_resolution: float = 0.3125
    """BEV grid (BevSpec convention). Paper: [-10, 10] m at 0.1 m (200 x 200); CPU default 64 x 64."""
    bev_channels: list[int] = field(default_factory=lambda: [32, 64])
    """BEV CNN stage widths, each stage a stride-2 conv + residual block."""
    token_grid: int = 16
    """BEV tokens form a token_grid x token_grid grid (16 x 16 = 256 tokens, as in E2E Parking); the goal
    cross-attention (and its visualized map) works at this resolution."""
    fusion_token_grid: int = 8
    """Grid of the tokens entering the fusion transformer: the goal-aware tokens are average-pooled from
    token_grid to this (CPU default 8 x 8 = 64 tokens, a 4x cheaper encoder and decoder memory); the paper-sized
    config keeps 16 (no pooling)."""

    # --- Goal ---------------------------------------------------------------------------------------------
    goal_fusion: str = "cross_attention"
    """"cross_attention": goal MLP -> query over the BEV tokens (the paper). "concat": a 0.8 m square at the
    goal as an extra BEV channel, no goal attention (E2E Parking's target channel, the "target concat" ablation)."""
    goal_scale_m: float = 10.0
    """Goal x, y are divided by this (the BEV half-range); psi enters as (cos, sin)."""
    goal_square_m: float = 0.8

    # --- Ego and pedestrians ------------------------------------------------------------------------------
    use_pedestrians: bool = True
    """False: the "w/o pedestrian" ablation (no pedestrian predictor, no ego-pedestrian attention)."""
    ego_state_indices: list[int] = field(default_factory=lambda: [0, 1, 2, 3])
    """Entries of observation.state fed to the ego MLP. The paper uses speed and acceleration ([0, 1]); our world
    also has a steering-rate limit and stop-to-shift gears, so the current steer angle and gear are included."""
    arc_hazard_input: bool = False
    """Exploratory, not in the paper (session 43): feed the network the pedestrian guard's arc test
    (:func:`lerobot_parkformer.guard.arc_hazards`, the expert's 6 m / 4 s / 0.4 m test on the car's own arc at its
    road-wheel angle) for the forward and the reverse gear, a (B, 2) {0, 1} vector computed from the raw
    pedestrian history, speed and wheel angle, through a bias-free linear map (zero-initialised, so a checkpoint
    without it fine-tunes from its own function) added to the motion context. A hand-made input, so a row with it
    stands beside ParkFormer. Needs ``use_pedestrians=True`` and the dataset's ``observation.state`` statistics.
    False (the default): the paper's inputs."""
    arc_hazard_lr_scale: float = 1.0
    """With ``arc_hazard_input``: the hazard map's learning rate is ``optimizer_lr`` times this (its own optimizer
    parameter group, as ACT's backbone group). At a fine-tune's learning rate the zero-initialised map barely moves
    in 1,000 steps (session 43: column norms 0.03-0.05 against a motion context of norm ~5.7)."""
    mirror_augment_prob: float = 0.0
    """Exploratory, not in the paper (session 44; :mod:`lerobot_parkformer.mirror`): in training, each sample of
    ``mirror_augment_scenarios`` is replaced by its mirror image (ego y -> -y in every input and target, the steer
    of its actions negated) with this probability. The lot and the car's kinematics are mirror-symmetric, so the
    mirror image is another valid demonstration; it teaches the network to steer without a handedness (the
    default's lot runs end with a heading error of one sign, ``bench/mirror_probe.py``). Needs steer bins
    symmetric about 0, the dataset's ``observation.state`` statistics and the batch's ``task`` strings. 0 (the
    default): off."""
    mirror_augment_scenarios: list[str] = field(default_factory=lambda: ["perpendicular"])
    """The scenarios (``gym_parking.env.TASK_DESCRIPTIONS`` keys, read from each sample's ``task``) whose samples
    ``mirror_augment_prob`` mirrors. The street is left out by default: its kerb is on one side, so its mirror
    image is a world the benchmark never shows."""
    ego_state_knockout: list[int] = field(default_factory=list)
    """Entries of observation.state (a subset of ``ego_state_indices``) fed to the ego MLP as 0, their normalized
    dataset mean, so the policy cannot use them while its layer shapes stay those of a checkpoint it fine-tunes.
    ``[1]`` removes the acceleration, which is the previous step's pedal: a shortcut by which a cloned policy keeps
    braking because it was braking (``docs/benchmark.md``, session 6)."""
    ego_state_noise_std: list[float] = field(default_factory=list)
    """Standard deviation of Gaussian noise added, in training only, to each ``ego_state_indices`` entry after
    normalization (so in units of the dataset's std; empty = no noise, else one value per entry). A cloned policy
    reads its own executed steer and pedal back from the state and keeps them (the "copycat" shortcut;
    ``docs/benchmark.md``, sessions 6 and 12); noise weakens that shortcut without taking the input away, as
    ``ego_state_knockout`` does. Evaluation always sees the clean state."""
    d_motion: int = 32
    """Width of the motion-context tokens (paper: 64)."""
    ped_hidden: int = 32
    """GRU hidden size of the pedestrian predictor (ParkFormer's code: 32)."""
    ped_future_steps: int = 10
    ped_teacher_forcing: float = 0.5
    ped_pos_scale: float = 10.0
    ped_vel_scale: float = 2.0
    ped_acc_scale: float = 5.0
    """Fixed divisors (m, m/s, m/s^2) of the pedestrian features; isotropic so directions are preserved."""
    n_motion_layers: int = 2
    """Ego-pedestrian cross-attention blocks (ParkFormer's code: 4)."""
    n_motion_heads: int = 4
    """Heads of the ego-pedestrian attention (ParkFormer's code: 8 over 64 dims)."""

    # --- Transformer --------------------------------------------------------------------------------------
    d_model: int = 128
    """Width of the BEV tokens (paper: 256). The fused tokens are d_model + d_motion wide."""
    n_heads: int = 8
    n_encoder_layers: int = 2
    n_decoder_layers: int = 2
    dim_feedforward: int = 320
    dropout: float = 0.1

    # --- Decoding -----------------------------------------------------------------------------------------
    decoding: str = "greedy"
    """"greedy" (argmax, E2E Parking's), "sample" (softmax sampling with ``temperature``) or "pedal_mass" (greedy,
    except that each pedal token first picks throttle or brake/coast by the summed probability of its bins, then
    the arg-max bin of that group: the full brake is one bin and a throttle is spread over several, so plain
    arg-max brakes even when most of the mass says pull away; docs/policy.md "Decoding") or "sample_standing"
    (greedy, except that a standing car's next pedal, the first token, is sampled with ``temperature``: where a
    greedy policy stands for good with a pull-away probability below one half, this one leaves with that
    probability each step, and it decodes a moving car exactly as greedy does; session 35, not the default) or
    "steer_mean" (greedy, except that each steer token is the bin nearest the expected steer of its distribution:
    the arg-max's pick among the fine near-zero steer bins carries a handedness that the distribution's mean has
    less of; session 45, not the default)."""
    temperature: float = 1.0
    steer_mean_window: float | None = None
    """``decoding="steer_mean"`` only: None takes the mean over every steer bin; a value (fraction of full lock)
    takes it over the bins within that distance of the arg-max bin. At a standstill before a shift the steer
    distribution has two peaks, the lock held and the opposite lock the next move needs; their mean is a steer
    that neither asks for, and the car stands there until the timeout (session 45). The window keeps the mean
    inside the arg-max's peak, where the handedness lives (a few of the fine bins near 0)."""
    steer_mean_lock_snap: float | None = None
    """``decoding="steer_mean"`` only (session 58, exploratory): where the arg-max steer bin is a full lock and the
    distribution's mean lies on the same side at least this far from straight (fraction of full lock), the steer
    token is that lock. The steer bins end at the lock, so a distribution peaked there has its mean inside it: in
    session 58's traces of slot 5's lane end the arg-max (and the expert) held the lock while the mean gave 0.82-0.97
    of it, and the car swung wide into the planter. A two-peaked distribution (hold or swing, session 45) has a mean
    near straight and is left to it. None: off (the plain mean). Measured at 0.8 (session 58, docs/benchmark.md):
    fewer street parks (31 runs won, 52 lost over four networks) and a lot OE outside the bar; it stays off."""
    steer_mean_when_standing: bool = True
    """``decoding="steer_mean"`` only: False decodes a standing car's steer (|speed| below ``standstill_speed``) by
    its arg-max and only a moving car's by its mean. The two-peaked steer before a shift (above) is a standing
    car's; the policy then reads the raw speed, from the checkpoint's saved preprocessor as with
    ``decoding="sample_standing"``."""
    steer_mean_in_forward: bool = True
    """``decoding="steer_mean"`` only: False decodes the steer of a car whose state gear is forward by its arg-max
    and only a reversing car's by its mean. Session 45's traces put the mean's cost on the forward pass (it swings
    early, and the car stands at the shift with the wrong lock) and its gain on the reverse (where greedy flips
    between the two full locks). Reads the raw gear from the checkpoint's saved preprocessor, as above."""
    pedal_mean_moving: bool = False
    """Exploratory, not in the paper (session 54; greedy or ``decoding="steer_mean"`` only): each pedal token of a
    moving car (raw |speed| at least ``standstill_speed``) is the bin nearest the expected pedal of its
    distribution instead of its arg-max; a standing car's pedal stays the arg-max, so pulling away is decided as
    before. Where the network hesitates between throttle and brake (the lane end's planter, session 48's traces:
    it throttles 0.9 s before the expert does), the mean is a coast or a light brake, not a throttle. Reads the raw
    speed from the checkpoint's saved preprocessor. Measured on the shipped stack at two seeds (docs/benchmark.md
    "Results (session 54)"): it lowers the street's SR (pooled 26 runs won, 62 lost); off by default."""
    pedal_mean_throttle_only: bool = False
    """``pedal_mean_moving`` only (session 54, exploratory): the mean replaces the arg-max only where the arg-max is
    a throttle and the mean is lower, so a throttle may shrink to a coast or a brake but a brake is never softened.
    Written to test whether ``pedal_mean_moving``'s lost street runs came from softened brakes; they did not: this
    variant loses more (pooled 22 won, 67 lost, parked-car hits two- to threefold), so the shrunk throttles are the
    cost (a car slowed at the same place turns in early, session 54's trace)."""
    mirror_ensemble: bool = False
    """Exploratory, not in the paper (session 44; :mod:`lerobot_parkformer.mirror`): decode every control token
    from the mean of the network's distribution for the observation and for its mirror image (ego y -> -y, the
    steer bins of the mirror read reversed), so the decoded steering has no handedness. The lot and the car's
    kinematics are mirror-symmetric; the street (kerb on one side) is not, so there the mirror image is a world the
    network has not seen: only the samples of ``mirror_ensemble_scenarios`` are mirrored, the others are decoded
    as without the ensemble. Costs a second row per sample in the encoder and decoder. Needs steer bins symmetric
    about 0 and the dataset's ``observation.state`` statistics. Applies to the decoded actions
    (``select_action``, ``predict_action_chunk``); ``explain`` and the probes read the network alone."""
    mirror_ensemble_scenarios: list[str] = field(default_factory=lambda: ["perpendicular"])
    """The scenarios (``gym_parking.env.TASK_DESCRIPTIONS`` keys, read from each sample's ``task``) whose samples
    ``mirror_ensemble`` mirrors. With both scenarios no ``task`` is needed (session 44's row me, which mirrored the
    street too and broke it there: SR 76.56 -> 17.97 %)."""
    ensemble_paths: list[str] = field(default_factory=list)
    """Exploratory, not in the paper (session 51), test time only: local checkpoint folders (written by
    ``lerobot-train``) of further ParkFormer networks that decode together with this one, a deep ensemble: every
    control token is chosen from the mean of the member networks' distributions (this network's and each
    member's, equal weights), and fed back to every member's decoder. The members' inputs are this batch, each
    with ``observation.state`` re-normalized by the member's own saved statistics; their action bins, perception
    and BEV grid must be this network's. Every decoding option, the mirror ensemble and the test-time rules are
    this config's and apply to the mixture; a member's own options are ignored. Costs one encoder and decoder
    pass per member and step. ``explain``, the probes and training read this network alone."""
    pedestrian_guard: str = "none"
    """A test-time rule on top of the network, not in the paper (session 38; :mod:`lerobot_parkformer.guard`):
    "arc" runs the expert's pedestrian test on the car's own arc (its road-wheel angle, the gear the decoded action
    asks for, 6 m, 4 s) on every selected action and replaces the pedal by a full brake where a walker is on the arc
    and the car would move; stateless. "arc_resume" also pulls a car it has held away again (see
    ``pedestrian_guard_resume_speed``); it keeps one mark per batch row, cleared by ``reset()``. Both need the
    dataset's ``observation.state`` statistics to read the raw speed and wheel angle (a checkpoint's saved
    preprocessor has them). "none" (the default): the network alone."""
    pedestrian_guard_margin_m: float = 0.4
    """Clearance the guard keeps between a predicted pedestrian disc and the car's outline, m (the expert's)."""
    pedestrian_guard_resume_speed: float = 0.3
    """"arc_resume": a car the guard has held stays marked until it moves at this speed (m/s) without a hold; while
    marked, standing, with the arc clear and a decoded pedal at or below zero, its next pedal is decoded from the
    throttle bins only (the guard stopped it where the network would not have, and a standing network rarely pulls
    away again: ``docs/benchmark.md``, session 38). Needs ``n_action_steps=1``."""
    pedestrian_guard_goal_radius_m: float = 1.0
    """"arc_resume" forces no pull-away while the slot centre is within this distance of the ego centre (m): a car
    stopped in its slot is left to finish."""
    pedestrian_guard_unstall_steps: int = 0
    """"arc_resume" only, exploratory (session 39): with N > 0, a car that has stood for N consecutive steps also
    gets the resume's forced pull-away (arc clear, decoded pedal at or below zero, outside the goal radius), whether
    or not the guard has held it: a stall breaker for the network's own standing stalls. 0 (the default): off."""
    pedestrian_guard_pullaway_check_m: float = 0.0
    """"arc_resume" only, exploratory (session 41): with L > 0 a forced pull-away (from a hold or the stall breaker)
    is given only where the car's outline, inflated by ``pedestrian_guard_pullaway_margin_m`` and swept L m along
    the pulled action's arc (the current road-wheel angle, the pulled gear) past where the car stands, covers no
    vehicle or obstacle cell of ``observation.bev``; elsewhere the network's own action stands. The walker test
    alone let the breaker drive stalled cars into parked neighbours (``docs/benchmark.md``, session 41). Needs
    ``perception="bev_gt"``, whose input raster it reads. 0 (the default): off."""
    pedestrian_guard_pullaway_margin_m: float = 0.1
    """Clearance, m, the pull-away check keeps between the swept outline and the BEV's occupied cell centres."""
    pedestrian_guard_lookahead_m: float = 0.0
    """Exploratory (session 48): with L > 0 the guard checks L m of arc plus the car's stopping length at its speed
    (one control step and a full brake: :func:`~lerobot_parkformer.guard.guard_lookaheads`), at most the expert's
    6 m, instead of the expert's 6 m for every car. A standing car checks L m: session 47's street timeouts were
    standing cars held for seconds by a walker 3-6 m along the arc. 0 (the default): the expert's 6 m."""
    obstacle_brake: bool = False
    """A test-time rule on top of the network, not in the paper (session 46, exploratory; an automatic emergency
    brake): on every selected control, a car that moves (|speed| >= ``standstill_speed``, swept in the direction
    it moves) or stands and is about to pull away (a decoded pedal > 0, swept in the decoded gear) has its outline,
    inflated by ``obstacle_brake_margin_m``, swept along its arc (the current road-wheel angle) over its stopping
    distance (:func:`~lerobot_parkformer.guard.stopping_lengths`: ``obstacle_brake_reaction_s`` and
    ``obstacle_brake_extra_m``); where that covers a vehicle or obstacle cell of ``observation.bev``, the pedal
    becomes a full brake (steer and gear stay the network's). Stateless. The street's collisions left under the
    pedestrian guard are parked cars and the planter, which the walker test does not see. Needs
    ``perception="bev_gt"`` and the dataset's ``observation.state`` statistics."""
    obstacle_brake_margin_m: float = 0.1
    """``obstacle_brake``: how far, m, the swept outline is inflated."""
    obstacle_brake_reaction_s: float = 0.1
    """``obstacle_brake``: seconds of travel at the current speed added to the braking distance."""
    obstacle_brake_extra_m: float = 0.1
    """``obstacle_brake``: metres added to the look-ahead (the whole look-ahead of a car about to pull away)."""
    obstacle_brake_pedal_aware: bool = False
    """``obstacle_brake`` (session 47, exploratory): the look-ahead also counts the speed the decoded throttle adds
    over ``obstacle_brake_reaction_s`` where it pushes along the car's motion (the brake can act one step later
    only: :func:`~lerobot_parkformer.guard.stopping_lengths` with ``throttle``); never shorter than without it.
    False (the default): the current speed alone, as in session 46."""
    obstacle_slow_speed: float = 0.0
    """A test-time rule on top of the network, not in the paper (session 52, exploratory): with v > 0, a speed
    limit of v m/s near obstacles. A car whose outline, inflated by ``obstacle_slow_margin_m`` and swept
    ``obstacle_slow_lookahead_m`` along its arc (the current road-wheel angle; in the direction it moves, or in the
    decoded gear when it stands), covers a vehicle or obstacle cell of ``observation.bev`` gets at most the pedal of
    the expert tracker's speed law towards v (``TrackerConfig.speed_gain`` x (v - |speed|), as a throttle of
    ``max_accel`` or a brake of ``max_brake``); a lower decoded pedal is kept. Why: on the street the network pulls
    towards slot 5's planter at 2-2.5 m/s while its wheel still turns, where the expert, whose speed profile slows
    down at the plan's curvature jumps, passes it at 0.7-0.9 m/s (``docs/benchmark.md``, session 48). Applied
    after the pedestrian guard and before the obstacle brake. Stateless. Needs ``perception="bev_gt"`` and the
    dataset's ``observation.state`` statistics. 0 (the default): off."""
    obstacle_slow_lookahead_m: float = 2.0
    """``obstacle_slow_speed``: metres of arc checked past where the car stands."""
    obstacle_slow_margin_m: float = 0.3
    """``obstacle_slow_speed``: how far, m, the swept outline is inflated."""
    obstacle_slow_goal_radius_m: float = 0.0
    """``obstacle_slow_speed`` (session 52, exploratory): no limit for a car whose centre is within this distance, m,
    of the slot centre (the ``observation.goal`` input). Why: with the limit everywhere the street's final
    alignments near the kerb and the parked cars end less square (OE 0.32 -> 0.57 deg on smdgohl,
    ``docs/benchmark.md``, session 52). 0 (the default): the limit applies everywhere."""
    park_hold: bool = False
    """A test-time rule on top of the network, not in the paper (session 47, exploratory): a car whose centre is
    within ``park_hold_radius_m`` of the slot centre (the ``observation.goal`` input), whose heading is within
    ``park_hold_yaw_deg`` of the slot axis (either way round) and whose |speed| is at most ``park_hold_speed`` gets a
    full brake, so that it stands still there until the run ends. The network alone often stops inside the slot's
    tolerances and then creeps on (E2E Parking's expert, whose labels it copies, corrects to a tighter goal), which
    times a parked car out or drives it into the planter (``docs/benchmark.md``, session 47). The box is a fraction
    of the world's tolerances (1.0 m along, 0.6 m across, 10 deg). Applied last, after the pedestrian guard and the
    obstacle brake. Needs the dataset's ``observation.state`` statistics to read the raw speed."""
    park_hold_radius_m: float = 0.3
    """``park_hold``: largest distance, m, of the ego centre from the slot centre."""
    park_hold_yaw_deg: float = 0.5
    """``park_hold``: largest heading error against the slot axis, degrees."""
    park_hold_speed: float = 0.5
    """``park_hold``: largest |speed|, m/s, at which the hold brakes (a full brake stops 0.5 m/s in 0.03 m)."""
    park_hold_late_steps: int = 0
    """``park_hold`` (session 50, exploratory): with N > 0, from the N-th control step after ``reset()`` on (0-based;
    at the env's 10 Hz, N / 10 s into the run) the heading bound is ``park_hold_late_yaw_deg`` instead of
    ``park_hold_yaw_deg``. Why: late in a run the network can shuttle forward and back through the slot centre at
    1-2 deg until the run times out; a looser bound from the start parks those runs but also holds every other car
    sooner, less squarely (on the street at 1.5 deg: 8 more parks and OE 0.42 -> 0.61 deg, ``docs/benchmark.md``,
    session 50). 0: off."""
    park_hold_late_yaw_deg: float = 1.5
    """``park_hold_late_steps`` > 0: the heading bound, degrees, from that step on (at least ``park_hold_yaw_deg``)."""

    # --- Losses -------------------------------------------------------------------------------------------
    hold_loss_weight: float = 1.0
    """Weight of the control loss on samples whose whole action chunk is a full brake (standing holds: yielding to a
    pedestrian, the final stop, a gear change). In the expert data about 17 % of frames are such holds and 84 % of
    the standstill frames are, so a cloned policy learns "stopped -> stay stopped" and never pulls away; a weight
    below 1 rebalances the classes. 1 = plain cross-entropy (the paper)."""
    yield_loss_weight: float = 1.0
    """Weight of the control loss on samples whose first target action is a full brake while a pedestrian is within
    ``yield_radius_m`` of the ego centre (the frames where the expert yields; multiplies ``hold_loss_weight``).
    Such frames are under 1 % of the expert data, and a probe of the round-4 checkpoint showed its brake decisions
    hardly change when the pedestrians are removed from its input (``docs/benchmark.md``, session 6). 1 = off."""
    near_pedestrian_loss_weight: float = 1.0
    """Weight of the control loss on every sample with a pedestrian within ``yield_radius_m``, braking or not (the
    states where a pedestrian decides between going and holding; about a quarter of the expert frames at 6 m).
    Unlike ``yield_loss_weight`` it does not favour braking. 1 = off."""
    go_loss_weight: float = 1.0
    """Weight of the control loss on samples where the ego stands (|speed| < ``standstill_speed``) and the first
    target action is not a full brake: the moments the expert pulls away (after a yield, a gear change, at the
    start). About 5 % of the frames against 17 % standing holds; a policy fine-tuned with ``yield_loss_weight``
    yields but then stands until the timeout (``docs/benchmark.md``, session 6), and this weight is the counterpart.
    Needs the dataset's ``observation.state`` statistics, which ``lerobot-train`` hands to the policy (speed is
    normalized in the batch). 1 = off."""
    standstill_speed: float = 0.05
    """Speed (m/s) below which the ego counts as standing for ``go_loss_weight``."""
    steer_change_loss_weight: float = 1.0
    """Weight of the control loss on steering keyframes: samples whose first target steer command differs from
    the road wheel's current angle (``observation.state`` entry 2, as a fraction of full lock) by more than
    ``steer_change_threshold``. Copying the current wheel angle predicts the steer command on most frames, so a
    cloned policy follows the expert's steer changes late (median 3 steps) and on the street keeps the lock into a
    parked car where the expert counter-steers (``docs/benchmark.md``, sessions 12 and 20); the keyframes are the
    frames where that shortcut is wrong (about 15 % of the frames at 0.25), the idea of keyframe-focused imitation
    (Wen et al., 2021). Needs the dataset's ``observation.state`` statistics, as ``go_loss_weight``. 1 = off."""
    steer_change_threshold: float = 0.25
    """Steer distance (fraction of full lock, in (0, 2]) above which a sample is a steering keyframe."""
    brake_onset_loss_weight: float = 1.0
    """Weight of the control loss on brake onsets, the pedal's keyframes: samples whose first target pedal is a full
    brake while the ego moves (|speed| >= ``standstill_speed``) and is not yet decelerating by more than
    ``brake_onset_decel`` (``observation.state`` entries 0 and 1: speed and longitudinal acceleration). The
    acceleration carries the last pedal, so "brake because braking" predicts every frame of a stop but its first;
    a cloned policy misses the first full brake before a walker (session 6: 28 % of yield onsets) and, on the
    street, before the planter (session 31's traces). Unlike ``yield_loss_weight`` it leaves sustained holds at
    their weight, the frames that taught session 6's freezes. Needs the dataset's ``observation.state``
    statistics, as ``go_loss_weight``. 1 = off."""
    brake_onset_decel: float = 2.5
    """Deceleration (m/s^2 against the direction of travel, > 0) at or above which a moving ego already brakes, so
    its full-brake target is no onset (full brake gives 5, coasting 0.3: ``VehicleParams``)."""
    brake_onset_near_pedestrian: bool = False
    """With ``brake_onset_loss_weight``: count only the onsets with a pedestrian within ``yield_radius_m`` (the yield
    onsets). On the lot's expert set 55 % of all onsets are the stop before a gear change and 19 % the final stop
    (``docs/benchmark.md``, session 33), and session 32's weight 3 on every onset brought back freezes, which sit
    where the car would stop to shift. Needs ``observation.pedestrians`` in the batch. False = every onset."""
    start_loss_weight: float = 1.0
    """Weight of the control loss on an episode's first ``start_loss_seconds`` (the batch's ``timestamp``): the
    moments the expert chooses its manoeuvre (on the street: turn in at once, or first swing out or back up
    straight when a planter closes the lane beside the car). One episode gives about 10 such frames of about 150.
    ``bench/start_probe.py`` found the round-5 default answers the first frame of every street episode that
    starts beside a lane-end planter with the usual turn-in (13 % agreement with the expert, on its own training
    data), and a weight of 5 did not change that (``docs/benchmark.md``, session 8). 1 = off."""
    start_loss_seconds: float = 1.0
    """Length (s from the episode's first frame) of the window ``start_loss_weight`` applies to."""
    yield_radius_m: float = 6.0
    """Pedestrian distance (m, ego centre to pedestrian centre) below which a full brake counts as yielding."""
    steer_only_from_episode: int | None = None
    """Training only (session 59, exploratory, None = off): the frames of episodes at or after this index (the
    batch's ``episode_index``) train their steer tokens only; their pedal, gear and EOS tokens carry no control
    loss. For a DAgger round appended last to a combined dataset (``parking-dataset combine`` keeps the sources'
    episode order, so the round starts at the sum of the earlier sources' episodes): the round's expert steer at
    the states the policy visits, without its pedal labels, which brake a moving car where the policy is off the
    expert's plan and taught sessions 24 and 49's rounds to stall (``docs/benchmark.md``). The decoder still reads
    the round's pedal and gear labels as its teacher-forced inputs."""
    ped_loss_weight: float = 1.0
    """Weight of the pedestrian trajectory loss (needs observation.pedestrians_future in the batch)."""
    depth_loss_weight: float = 0.0
    """Weight of the auxiliary depth CE (needs observation.depth; cameras only). E2E Parking trains with it."""
    bev_seg_loss_weight: float = 0.0
    """Weight of the auxiliary BEV-segmentation BCE (needs observation.bev; cameras only)."""
    bev_seg_pos_weight: list[float] = field(default_factory=lambda: [1.0, 2.0, 2.0, 2.0, 1.0])
    """BCE positive-class weights per BEV class (ego, vehicle, pedestrian, target, obstacle)."""

    # --- Action bins (the tokenizer is rebuilt from these; checkpoints are self-contained) ----------------
    throttle_brake_bins: list[float] = field(default_factory=lambda: list(DEFAULT_ACTION_BINS.throttle_brake))
    steer_bins: list[float] = field(default_factory=lambda: list(DEFAULT_ACTION_BINS.steer))
    reverse_bins: list[float] = field(default_factory=lambda: list(DEFAULT_ACTION_BINS.reverse))
    action_bins_from_dataset: bool = True
    """When the policy is made from a dataset, replace the bins above by ``<root>/meta/action_bins.json``."""

    # --- Optimizer ----------------------------------------------------------------------------------------
    optimizer_lr: float = 1e-4
    optimizer_weight_decay: float = 1e-4
    optimizer_grad_clip_norm: float = 10.0
    scheduler_warmup_steps: int | None = None
    """LeRobot's ``cosine_annealing_with_warmup`` schedule: linear warm-up over this many steps, then cosine decay
    to zero at the run's last step (``--steps``). None: constant learning rate."""

    def __post_init__(self) -> None:
        super().__post_init__()
        for name, value, allowed in (
            ("perception", self.perception, PERCEPTIONS),
            ("goal_fusion", self.goal_fusion, GOAL_FUSIONS),
            ("backbone", self.backbone, BACKBONES),
            ("decoding", self.decoding, DECODINGS),
            ("pedestrian_guard", self.pedestrian_guard, PEDESTRIAN_GUARDS),
        ):
            if value not in allowed:
                raise ValueError(f"ParkformerConfig.{name} must be one of {allowed}, got {value!r}")
        if self.pedal_mean_moving and self.decoding not in ("greedy", "steer_mean"):
            raise ValueError(
                "pedal_mean_moving decodes the pedal by its mean and needs decoding='greedy' or 'steer_mean', "
                f"got decoding={self.decoding!r} (which decides the pedal otherwise)"
            )
        if self.pedal_mean_throttle_only and not self.pedal_mean_moving:
            raise ValueError("pedal_mean_throttle_only refines pedal_mean_moving, which is off")
        if self.steer_mean_window is not None and not self.steer_mean_window > 0:
            raise ValueError(
                f"steer_mean_window must be > 0 (fraction of full lock), got {self.steer_mean_window}"
            )
        if self.steer_mean_lock_snap is not None:
            if self.decoding != "steer_mean":
                raise ValueError(
                    f"steer_mean_lock_snap refines decoding='steer_mean', got decoding={self.decoding!r}"
                )
            if not 0 < self.steer_mean_lock_snap <= 1:
                raise ValueError(
                    "steer_mean_lock_snap must be in (0, 1] (fraction of full lock), "
                    f"got {self.steer_mean_lock_snap}"
                )
        if self.steer_lead_steps < 0 or self.n_action_steps + self.steer_lead_steps > self.n_future_steps:
            raise ValueError(
                "steer_lead_steps must be >= 0 with n_action_steps + steer_lead_steps <= "
                f"n_future_steps={self.n_future_steps}, got {self.steer_lead_steps} "
                f"(n_action_steps={self.n_action_steps})"
            )
        if not 1 <= self.n_action_steps <= self.n_future_steps:
            raise ValueError(
                f"n_action_steps must be in [1, n_future_steps={self.n_future_steps}], got {self.n_action_steps}"
            )
        if self.n_obs_steps != 1:
            raise ValueError(
                f"ParkFormer uses the current observation only; got n_obs_steps={self.n_obs_steps}"
            )
        if (self.d_model + self.d_motion) % self.n_heads:
            raise ValueError(f"d_model + d_motion must be divisible by n_heads={self.n_heads}")
        if self.d_motion % self.n_motion_heads:
            raise ValueError(f"d_motion must be divisible by n_motion_heads={self.n_motion_heads}")
        if self.d_model % 4 or self.d_motion % 2:
            raise ValueError("d_model must be divisible by 4 and d_motion by 2 (sine-cosine encodings)")
        if self.token_grid % self.fusion_token_grid:
            raise ValueError(
                f"fusion_token_grid={self.fusion_token_grid} must divide token_grid={self.token_grid}"
            )
        if len(self.backbone_blocks) != 2:
            raise ValueError(
                f"backbone_blocks needs 2 entries (stride 4, stride 8), got {self.backbone_blocks}"
            )
        if len(self.backbone_channels) != 3:
            raise ValueError(f"backbone_channels needs 3 stage widths, got {self.backbone_channels}")
        for name in (
            "hold_loss_weight",
            "yield_loss_weight",
            "near_pedestrian_loss_weight",
            "go_loss_weight",
            "start_loss_weight",
            "steer_change_loss_weight",
            "brake_onset_loss_weight",
        ):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not set(self.ego_state_knockout) <= set(self.ego_state_indices):
            raise ValueError(
                f"ego_state_knockout {self.ego_state_knockout} must be a subset of ego_state_indices "
                f"{self.ego_state_indices}"
            )
        if self.ego_state_noise_std:
            if len(self.ego_state_noise_std) != len(self.ego_state_indices):
                raise ValueError(
                    f"ego_state_noise_std needs one value per ego_state_indices entry "
                    f"({len(self.ego_state_indices)}), got {self.ego_state_noise_std}"
                )
            if not all(math.isfinite(v) and v >= 0 for v in self.ego_state_noise_std):
                raise ValueError(
                    f"ego_state_noise_std must be finite and >= 0, got {self.ego_state_noise_std}"
                )
        if self.steer_only_from_episode is not None and (
            isinstance(self.steer_only_from_episode, bool) or self.steer_only_from_episode < 0
        ):
            raise ValueError(
                f"steer_only_from_episode must be an episode index >= 0 or None, got {self.steer_only_from_episode}"
            )
        if self.start_loss_seconds <= 0:
            raise ValueError(f"start_loss_seconds must be > 0, got {self.start_loss_seconds}")
        if self.standstill_speed <= 0:
            raise ValueError(f"standstill_speed must be > 0, got {self.standstill_speed}")
        if not 0 < self.steer_change_threshold <= 2:
            raise ValueError(f"steer_change_threshold must be in (0, 2], got {self.steer_change_threshold}")
        if not (math.isfinite(self.brake_onset_decel) and self.brake_onset_decel > 0):
            raise ValueError(f"brake_onset_decel must be a finite number > 0, got {self.brake_onset_decel}")
        if self.brake_onset_near_pedestrian and self.brake_onset_loss_weight == 1.0:
            raise ValueError(
                "brake_onset_near_pedestrian selects onsets for brake_onset_loss_weight, which is off (1)"
            )
        if not (math.isfinite(self.arc_hazard_lr_scale) and self.arc_hazard_lr_scale > 0):
            raise ValueError(
                f"arc_hazard_lr_scale must be a finite number > 0, got {self.arc_hazard_lr_scale}"
            )
        if self.arc_hazard_lr_scale != 1.0 and not self.arc_hazard_input:
            raise ValueError("arc_hazard_lr_scale scales the hazard map of arc_hazard_input, which is off")
        if not (math.isfinite(self.mirror_augment_prob) and 0.0 <= self.mirror_augment_prob <= 1.0):
            raise ValueError(f"mirror_augment_prob must be in [0, 1], got {self.mirror_augment_prob}")
        for name in ("mirror_augment_scenarios", "mirror_ensemble_scenarios"):
            chosen = getattr(self, name)
            if not chosen or set(chosen) - set(TASK_DESCRIPTIONS):
                raise ValueError(
                    f"{name} must be a non-empty subset of {sorted(TASK_DESCRIPTIONS)}, got {chosen}"
                )
        if self.arc_hazard_input and not self.use_pedestrians:
            raise ValueError(
                "arc_hazard_input=True needs use_pedestrians=True (it reads observation.pedestrians)"
            )
        if self.pedestrian_guard != "none" and not self.use_pedestrians:
            raise ValueError(f"pedestrian_guard={self.pedestrian_guard!r} needs use_pedestrians=True")
        if self.pedestrian_guard == "arc_resume" and self.n_action_steps != 1:
            raise ValueError(
                f"pedestrian_guard='arc_resume' needs n_action_steps=1, got {self.n_action_steps}"
            )
        if self.pedestrian_guard_resume_speed <= 0 or self.pedestrian_guard_goal_radius_m < 0:
            raise ValueError(
                "pedestrian_guard_resume_speed must be > 0 and pedestrian_guard_goal_radius_m >= 0, got "
                f"{self.pedestrian_guard_resume_speed} and {self.pedestrian_guard_goal_radius_m}"
            )
        if self.pedestrian_guard_unstall_steps < 0:
            raise ValueError(
                f"pedestrian_guard_unstall_steps must be >= 0, got {self.pedestrian_guard_unstall_steps}"
            )
        if self.pedestrian_guard_unstall_steps > 0 and self.pedestrian_guard != "arc_resume":
            raise ValueError(
                "pedestrian_guard_unstall_steps > 0 forces pull-aways through the resume of "
                f"pedestrian_guard='arc_resume', got pedestrian_guard={self.pedestrian_guard!r}"
            )
        lookahead = self.pedestrian_guard_lookahead_m
        if not math.isfinite(lookahead) or lookahead < 0:
            raise ValueError(f"pedestrian_guard_lookahead_m must be finite and >= 0, got {lookahead}")
        if lookahead > 0 and self.pedestrian_guard == "none":
            raise ValueError(
                "pedestrian_guard_lookahead_m > 0 sets the guard's look-ahead, got pedestrian_guard='none'"
            )
        if self.pedestrian_guard_margin_m < 0:
            raise ValueError(f"pedestrian_guard_margin_m must be >= 0, got {self.pedestrian_guard_margin_m}")
        check, margin = self.pedestrian_guard_pullaway_check_m, self.pedestrian_guard_pullaway_margin_m
        if not (math.isfinite(check) and check >= 0 and math.isfinite(margin) and margin >= 0):
            raise ValueError(
                "pedestrian_guard_pullaway_check_m and pedestrian_guard_pullaway_margin_m must be finite and >= 0, "
                f"got {check} and {margin}"
            )
        if check > 0 and self.pedestrian_guard != "arc_resume":
            raise ValueError(
                "pedestrian_guard_pullaway_check_m > 0 checks the pull-aways of pedestrian_guard='arc_resume', got "
                f"pedestrian_guard={self.pedestrian_guard!r}"
            )
        if check > 0 and self.perception != "bev_gt":
            raise ValueError(
                "pedestrian_guard_pullaway_check_m > 0 reads the GT BEV raster ('observation.bev'), the input of "
                f"perception='bev_gt', got perception={self.perception!r}"
            )
        brake = (self.obstacle_brake_margin_m, self.obstacle_brake_reaction_s, self.obstacle_brake_extra_m)
        if not all(math.isfinite(v) and v >= 0 for v in brake):
            raise ValueError(
                "obstacle_brake_margin_m, obstacle_brake_reaction_s and obstacle_brake_extra_m must be finite and "
                f">= 0, got {brake}"
            )
        slow = (self.obstacle_slow_speed, self.obstacle_slow_margin_m, self.obstacle_slow_goal_radius_m)
        if not all(math.isfinite(v) and v >= 0 for v in slow) or not (
            math.isfinite(self.obstacle_slow_lookahead_m) and self.obstacle_slow_lookahead_m > 0
        ):
            raise ValueError(
                "obstacle_slow_speed, obstacle_slow_margin_m and obstacle_slow_goal_radius_m must be finite and >= 0 "
                "and obstacle_slow_lookahead_m "
                f"finite and > 0, got {slow} and {self.obstacle_slow_lookahead_m}"
            )
        if self.obstacle_slow_speed > 0 and self.perception != "bev_gt":
            raise ValueError(
                "obstacle_slow_speed > 0 reads the GT BEV raster ('observation.bev'), the input of "
                f"perception='bev_gt', got perception={self.perception!r}"
            )
        hold = (self.park_hold_radius_m, self.park_hold_yaw_deg, self.park_hold_speed)
        if not all(math.isfinite(v) and v > 0 for v in hold):
            raise ValueError(
                f"park_hold_radius_m, park_hold_yaw_deg and park_hold_speed must be finite and > 0, got {hold}"
            )
        if self.park_hold_late_steps < 0 or not (
            math.isfinite(self.park_hold_late_yaw_deg)
            and self.park_hold_late_yaw_deg >= self.park_hold_yaw_deg
        ):
            raise ValueError(
                "park_hold_late_steps must be >= 0 and park_hold_late_yaw_deg finite and >= park_hold_yaw_deg, got "
                f"{self.park_hold_late_steps} and {self.park_hold_late_yaw_deg} (park_hold_yaw_deg "
                f"{self.park_hold_yaw_deg})"
            )
        if any(not isinstance(p, str) or not p for p in self.ensemble_paths):
            raise ValueError(f"ensemble_paths must be non-empty folder paths, got {self.ensemble_paths}")
        if self.obstacle_brake and self.perception != "bev_gt":
            raise ValueError(
                "obstacle_brake reads the GT BEV raster ('observation.bev'), the input of perception='bev_gt', got "
                f"perception={self.perception!r}"
            )
        if self.yield_radius_m <= 0:
            raise ValueError(f"yield_radius_m must be > 0, got {self.yield_radius_m}")
        if self.temperature <= 0:
            raise ValueError(f"temperature must be > 0, got {self.temperature}")
        self.action_bins  # noqa: B018  (validates the bin lists)
        self.bev_spec  # noqa: B018

    # --- Derived ------------------------------------------------------------------------------------------
    @property
    def action_bins(self) -> ActionBins:
        return ActionBins(
            throttle_brake=tuple(self.throttle_brake_bins),
            steer=tuple(self.steer_bins),
            reverse=tuple(self.reverse_bins),
        )

    def set_action_bins(self, bins: ActionBins) -> None:
        self.throttle_brake_bins = list(bins.throttle_brake)
        self.steer_bins = list(bins.steer)
        self.reverse_bins = list(bins.reverse)

    @property
    def bev_spec(self) -> BevSpec:
        return BevSpec(self.bev_x_min, self.bev_x_max, self.bev_y_min, self.bev_y_max, self.bev_resolution)

    @property
    def camera_keys(self) -> list[str]:
        return [f"{OBS_IMAGE_PREFIX}{name}" for name in self.camera_names]

    def required_input_keys(self) -> list[str]:
        """Observation keys every forward / select_action batch must hold."""
        keys = self.camera_keys if self.perception == "cameras" else [OBS_BEV]
        keys = [*keys, OBS_STATE, OBS_GOAL]
        if self.use_pedestrians:
            keys.append(OBS_PEDESTRIANS)
        return keys

    # --- LeRobot's PreTrainedConfig interface --------------------------------------------------------------
    def get_optimizer_preset(self) -> AdamWConfig:
        return AdamWConfig(
            lr=self.optimizer_lr,
            weight_decay=self.optimizer_weight_decay,
            grad_clip_norm=self.optimizer_grad_clip_norm,
        )

    def get_scheduler_preset(self) -> CosineAnnealingWithWarmupSchedulerConfig | None:
        if self.scheduler_warmup_steps is None:
            return None
        return CosineAnnealingWithWarmupSchedulerConfig(num_warmup_steps=self.scheduler_warmup_steps)

    def validate_features(self) -> None:
        missing = [k for k in self.required_input_keys() if k not in (self.input_features or {})]
        if missing:
            raise ValueError(
                f"ParkFormer (perception={self.perception!r}, use_pedestrians={self.use_pedestrians}) needs the "
                f"input features {missing}; the dataset/env provides {sorted(self.input_features or {})}"
            )
        if self.perception == "cameras":
            shapes = {tuple(self.input_features[k].shape) for k in self.camera_keys}
            if len(shapes) != 1:
                raise ValueError(f"All cameras must share one shape, got {shapes}")
            (shape,) = shapes
            if len(shape) != 3 or shape[0] != 3 or shape[1] % 8 or shape[2] % 8:
                raise ValueError(f"Camera features must be (3, H, W) with H, W divisible by 8, got {shape}")
        if self.action_feature is not None and tuple(self.action_feature.shape) != (3,):
            raise ValueError(
                f"ParkFormer's action is (3,) [throttle_brake, steer, reverse], got {self.action_feature.shape}"
            )

    @property
    def image_size(self) -> tuple[int, int]:
        """(H, W) of the cameras, read from the input features (default 128 x 128 when unknown)."""
        for key in self.camera_keys:
            ft = (self.input_features or {}).get(key)
            if ft is not None:
                return int(ft.shape[1]), int(ft.shape[2])
        return (128, 128)

    @property
    def observation_delta_indices(self) -> None:
        return None

    @property
    def action_delta_indices(self) -> list[int]:
        return list(range(self.n_future_steps))

    @property
    def reward_delta_indices(self) -> None:
        return None
