"""DAgger data: a trained policy drives, the expert labels every frame (Ross, Gordon and Bagnell, 2011).

Behaviour cloning trains on the states the expert visits; a policy that drifts half a slot sideways reaches states
the expert never showed it, and its errors compound (``docs/benchmark.md``, failure modes). DAgger records the
states the *policy* visits, each labelled with what the expert would do there, and trains on the union of both
datasets.

The recorder (``parking-dataset record --dagger CHECKPOINT``) drives each episode with :class:`DaggerDriver`:

- the frame's recorded ``action`` is the expert's label at that observation (:meth:`DaggerDriver.act`);
- the env executes the policy's action, or with probability ``expert_share`` per step the expert's own (the
  mixture policy of DAgger's first iterations), via :meth:`DaggerDriver.executed_action`;
- with ``stall_takeover_s`` the expert also takes over for ``takeover_steps`` steps whenever the car has stood
  still that long and the expert's label pulls away: the policy's stalls (standing with the brake on where the
  expert would go, ``bench/stall_probe.py``) then last that long in the data, each standing frame labelled with
  the pull-away, instead of being broken within a step or two by the random share;
- the expert follows its plan with its lateral and heading feedback; once the car is further off than the
  tracker's deviation limits the label is a full brake, and at a standstill the expert re-plans from where the car
  is (up to :data:`DAGGER_MAX_REPLANS` times an episode), so the labels show how to recover;
- with ``replan_while_moving`` the expert re-plans at once, on the move (up to :data:`DAGGER_MAX_REPLANS_MOVING`),
  and its labels drive on along the new path when the car rolls in its first segment's direction: a drifting
  policy's frames are no longer labelled full brakes until the car stands, which near the slot also end the episode
  where the car happens to stop (``docs/benchmark.md``, session 24).

The mixing draw has its own generator seeded by the episode seed, and the policy runs on one CPU thread in
inference mode, so the same seed and checkpoint give the same episode.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from gym_parking.action_bins import DEFAULT_ACTION_BINS
from gym_parking.expert.controller import YieldConfig
from gym_parking.expert.expert import ExpertConfig, ParkingExpert, with_opening_margin

DAGGER_MAX_REPLANS = 12
"""Re-plans the labelling expert may make per episode (the expert's own episodes allow 4): a drifting policy needs
a fresh plan after every large deviation."""
DAGGER_MAX_REPLANS_MOVING = 24
"""... with ``replan_while_moving``: a re-plan no longer waits for the car to stop, so a policy that drifts again
after each fresh plan uses them up faster (the DAgger street round of session 24 used at most 6 stopping ones)."""
MIXING_SEED = 0xDA66E
"""Second word of the mixing generator's seed (the first is the episode seed)."""


class DaggerDriver:
    """Driver for the recorder: a LeRobot policy checkpoint drives, :class:`ParkingExpert` labels.

    Args:
        policy_path: a ``pretrained_model`` folder (``config.json`` + ``model.safetensors`` + processors).
        expert_share: probability, per step, that the env executes the expert's label instead of the policy's
            action (0: the policy drives alone).
        device: torch device of the policy (``cpu``; recorder workers are CPU processes).
        stall_takeover_s: when the car has stood still (|speed| below the vehicle's ``standstill_speed``, the
            env's control period per step; both read from the env at :meth:`reset`) for at least this many
            seconds and the expert's label is a throttle, the expert's labels are executed for the next
            ``takeover_steps`` steps (None: off).
        takeover_steps: length of such a takeover, steps (10 = 1 s).
        expert_opening_margin: the labelling expert's street plans hold this clearance over their opening, m
            (``gym_parking.expert.with_opening_margin``; None: its usual margins).
        replan_while_moving: the labelling expert re-plans on the move (``ExpertConfig.replan_while_moving``).
        yield_path: whose swept path the labelling expert's pedestrian guard checks (``YieldConfig.path``).
    """

    def __init__(
        self,
        policy_path: str | Path,
        expert_share: float = 0.0,
        device: str = "cpu",
        stall_takeover_s: float | None = None,
        takeover_steps: int = 10,
        expert_opening_margin: float | None = None,
        replan_while_moving: bool = False,
        yield_path: str = "plan",
    ) -> None:
        import torch

        from lerobot_parkformer.benchmark.runner import load_policy

        if not 0.0 <= expert_share <= 1.0:
            raise ValueError(f"expert_share must be in [0, 1], got {expert_share}")
        if stall_takeover_s is not None and not (math.isfinite(stall_takeover_s) and stall_takeover_s > 0):
            raise ValueError(f"stall_takeover_s must be a positive number of seconds, got {stall_takeover_s}")
        if takeover_steps < 1:
            raise ValueError(f"takeover_steps must be >= 1, got {takeover_steps}")
        path = Path(policy_path)
        if not (path / "config.json").is_file():
            raise FileNotFoundError(
                f"DAgger policy checkpoint {path} has no config.json (a pretrained_model folder?)"
            )
        # Recorder workers share the cores; one thread each is also what makes inference reproducible.
        torch.set_num_threads(1)
        expert_config = replace(
            ExpertConfig(),
            max_replans=DAGGER_MAX_REPLANS_MOVING if replan_while_moving else DAGGER_MAX_REPLANS,
            replan_while_moving=replan_while_moving,
            yielding=YieldConfig(path=yield_path),
        )
        if expert_opening_margin is not None:
            expert_config = with_opening_margin(expert_config, expert_opening_margin)
        self.expert = ParkingExpert(expert_config, snap=DEFAULT_ACTION_BINS)
        self.loaded = load_policy(path, "perpendicular", device=device)
        self.expert_share = float(expert_share)
        self.stall_takeover_s = stall_takeover_s
        self.takeover_steps = int(takeover_steps)
        self._standing_s = 0.0
        self._takeover_left = 0
        self.takeovers = 0
        """Stall takeovers in the current episode."""
        self._standstill_speed = 0.0  # set from the env at reset()
        self._step_s = 0.0
        self.rng = np.random.default_rng([0, MIXING_SEED])
        self.task = ""
        self._executed: np.ndarray | None = None
        self.policy_steps = 0
        """Steps of the current episode the policy's action was executed."""

    # The recorder reads these after each episode (``parking_dataset.episode.DRIVER_STATS``).
    @property
    def plan_time(self) -> float:
        return self.expert.plan_time

    @property
    def act_time(self) -> float:
        return self.expert.act_time

    @property
    def replans(self) -> int:
        return self.expert.replans

    @property
    def holds(self) -> int:
        return self.expert.holds

    def seed_episode(self, seed: int) -> None:
        """Seed the per-step mixing draw with the episode seed (called by the recorder before ``reset``)."""
        self.rng = np.random.default_rng([int(seed), MIXING_SEED])

    def reset(self, env: Any) -> None:
        """Plan the expert for the env's new episode and clear the policy's state."""
        self.expert.reset(env)
        self.loaded.policy.reset()
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        self.task = u.task_description
        self._standstill_speed = u.params.standstill_speed
        self._step_s = u.control_dt
        self._executed = None
        self.policy_steps = 0
        self._standing_s = 0.0
        self._takeover_left = 0
        self.takeovers = 0

    def act(self, obs: dict[str, Any]) -> np.ndarray:
        """The expert's label for ``obs`` (what the frame records); also decides what the env executes."""
        label = self.expert.act(obs)
        # The policy runs every step, executed or not, so its own state (pedestrian history, action queue) is
        # the one it would have driving alone.
        proposed = self.policy_action(obs)
        draw = (
            self.rng.random()
        )  # drawn every step, so the random share is the same with or without takeovers
        standing = abs(float(obs["agent_pos"][0])) < self._standstill_speed
        self._standing_s = self._standing_s + self._step_s if standing else 0.0
        if (
            self._takeover_left == 0
            and self.stall_takeover_s is not None
            and self._standing_s >= self.stall_takeover_s - 1e-9
            and label[0] > 0
        ):
            self._takeover_left = self.takeover_steps
            self.takeovers += 1
        if self._takeover_left > 0:
            self._takeover_left -= 1
            self._executed = label
        elif draw < self.expert_share:
            self._executed = label
        else:
            self._executed = proposed
            self.policy_steps += 1
        return label

    def executed_action(self) -> np.ndarray:
        """The (3,) control the env executes for the observation last given to :meth:`act`."""
        if self._executed is None:
            raise RuntimeError("executed_action() before act()")
        return self._executed

    def policy_action(self, obs: dict[str, Any]) -> np.ndarray:
        """The policy's (3,) control for one env observation, through the same processors as lerobot-eval."""
        import torch
        from lerobot.utils.constants import ACTION

        lp = self.loaded
        observation = self._policy_batch(obs)
        with torch.inference_mode():
            action = lp.policy.select_action(observation)
        action = lp.env_postprocessor({ACTION: lp.postprocessor(action)})[ACTION]
        return action.to("cpu").numpy()[0].astype(np.float32)

    def _policy_batch(self, obs: dict[str, Any]) -> dict[str, Any]:
        """One env observation -> the policy's batch of one, through the same processors as lerobot-eval."""
        from lerobot.envs import preprocess_observation

        from lerobot_parkformer.benchmark.runner import _stack_obs

        lp = self.loaded
        observation = preprocess_observation(_stack_obs([obs]))  # a batch of one, as the benchmark builds it
        observation["task"] = [self.task]
        return lp.preprocessor(lp.env_preprocessor(observation))

    def policy_go_probability(self, obs: dict[str, Any]) -> float:
        """The probability the policy gives to a throttle as its next pedal for ``obs`` (a probe; no state kept)."""
        import torch

        with torch.inference_mode():
            return float(self.loaded.policy.pedal_go_probability(self._policy_batch(obs))[0])
