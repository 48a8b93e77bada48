"""`tamp_mj/CanStorage-v0`: the can_storage RDDL model as a Gymnasium environment, stepping a world of tamp_mj.episode."""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from tamp_mj.actions import describe
from tamp_mj.envs.reward import shaping
from tamp_mj.envs.spaces import action_layout, observation_layout
from tamp_mj.episode import SimulatorWorld, World, WorldStep
from tamp_mj.errors import UsageError
from tamp_mj.problem import Problem, load_problem
from tamp_mj.symbolic_state import SymbolicState

OPTIONS = ("instance", "domain", "booleans", "shaped_reward", "render_mode", "problem")
"""The environment's keyword options; any other is a UsageError, not Python's TypeError."""

SEED_RANGE = 2**31 - 1
"""Seeds drawn for the world's noise on a reset without a seed come from the environment's own generator."""


class CanStorageEnv(gym.Env):
    """The exact RDDL dynamics: observation = every grounded state fluent, action = one step's action fluents.

    Terminates at the goal (the domain's reward 1), truncates at the instance's horizon. Options:
    `instance` (0-3 or a path), `domain` (a name of tamp_mj.rddl_files.DOMAINS or a path), `booleans`
    ('multibinary' or 'discrete', see tamp_mj.envs.spaces), `shaped_reward` (the scale of the
    potential-based shaping of tamp_mj.envs.reward; 0, the default, is the domain's reward alone),
    `render_mode` ('rgb_array': the top-down drawing of the symbolic state)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        instance: int | str | Path = 0,
        domain: str | Path = "deterministic",
        booleans: str = "multibinary",
        shaped_reward: float = 0.0,
        render_mode: str | None = None,
        problem: Problem | None = None,
        **unknown: Any,
    ) -> None:
        if unknown:
            name = sorted(unknown)[0]
            close = difflib.get_close_matches(name, OPTIONS, n=1)
            hint = f"did you mean {close[0]}?" if close else f"the options are {', '.join(OPTIONS)}"
            raise UsageError(name, f"not an option of this environment; {hint}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UsageError("render_mode", f"must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        if isinstance(shaped_reward, bool) or not isinstance(shaped_reward, (int, float, np.number)) or not (
                np.isfinite(shaped_reward) and shaped_reward >= 0):
            raise UsageError("shaped_reward", f"must be a finite scale >= 0, got {shaped_reward!r}")
        self.problem = problem if problem is not None else load_problem(instance, domain)
        self.render_mode = render_mode
        self.shaped_reward = float(shaped_reward)
        self.observations = observation_layout(self.problem)
        self.actions = action_layout(self.problem, booleans)
        self.observation_space = self.observations.space
        self.action_space = self.actions.space
        self.observation_names = self.observations.names
        self.horizon = self.problem.horizon
        self.world = self._make_world()
        self._state: SymbolicState | None = self.problem.initial
        self._steps = 0
        self._last: WorldStep | None = None

    def _make_world(self) -> World:
        return SimulatorWorld(self.problem)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Back to the instance's initial state; the world's noise is seeded from `seed` (same seed, same episode)."""
        super().reset(seed=seed)
        self.world.reset(int(self.np_random.integers(SEED_RANGE)))
        self._state, self._steps, self._last = self.world.state(), 0, None
        return self.observations.encode(self.world.fluents()), self._info()

    def step(self, action: dict) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Applies one step's action in the world; reward = the domain's, plus the shaping term if asked.
        An action the space does not contain raises PreconditionError naming the field, and changes nothing."""
        grounded = self.actions.decode(action, self._steps)
        before = self._state
        step = self.world.step(grounded)
        self._steps += 1
        self._last = step
        info = self._info(step)
        stopped = self._after_step(step, info)
        terminated = bool(step.goal_reached)
        truncated = not terminated and (stopped or self._steps >= self.horizon)
        reward = float(step.reward)
        if self.shaped_reward:
            reward += self.shaped_reward * shaping(self.problem, before, step.state, terminated)
        self._state = step.state
        return self.observations.encode(step.fluents), reward, terminated, truncated, info

    def _after_step(self, step: WorldStep, info: dict[str, Any]) -> bool:
        """Whatever a world needs after a step; True if the episode cannot go on."""
        return False

    def _info(self, step: WorldStep | None = None) -> dict[str, Any]:
        info: dict[str, Any] = {"fluents": self.observation_names, "step": self._steps}
        if step is not None:
            info["action"] = describe(step.action)
            info["goal_reached"] = bool(step.goal_reached)
            info["domain_reward"] = float(step.reward)
        return info

    def render(self) -> np.ndarray | None:
        """The top-down drawing of the current symbolic state, as an RGB array (rgb_array mode)."""
        if self.render_mode != "rgb_array":
            return None
        from tamp_mj.render import draw_state  # matplotlib and OpenGL load only when rendering
        from tamp_mj.render.view import HEIGHT, WIDTH

        state = self._state if self._state is not None else self.problem.initial
        caption = f"step {self._steps}" + (f": {describe(self._last.action)}" if self._last is not None else "")
        return draw_state(self.problem, state, caption, WIDTH, HEIGHT)
