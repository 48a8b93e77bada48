"""The functional can_storage environment: gymnax's interface over the exact model compiled to JAX."""

from __future__ import annotations

from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from tamp_mj.envs.functional import spaces
from tamp_mj.envs.functional.actions import LiftedActions
from tamp_mj.envs.functional.shaping import FLUENTS, shaping
from tamp_mj.envs.spaces import action_layout, observation_layout
from tamp_mj.errors import UsageError
from tamp_mj.jax_model import Fluents, compile_model
from tamp_mj.problem import Problem


class EnvState(NamedTuple):
    """One environment's state: every lifted state fluent, and the steps taken since the reset."""

    fluents: Fluents
    time: jax.Array


class EnvParams(NamedTuple):
    """What an episode starts from and how it is paid: one instance's non-fluents and initial state, batchable."""

    non_fluents: Fluents
    initial: Fluents
    horizon: jax.Array
    shaped_reward: jax.Array
    discount: jax.Array


class CanStorageFunctional:
    """`tamp_mj/CanStorage-v0` as pure functions of (key, state, action, params): jit and vmap them.

    The same observation vector (float32, every grounded state fluent, clipped into the space), the
    same actions (the layout's 'moves' with 'booleans' or 'primitive'), reward (the domain's, plus the
    shaping term at scale `params.shaped_reward`) and termination (the domain's termination; truncated
    at the horizon). `step` resets an environment whose episode ended, as gymnax's environments do:
    the observation returned then is the new episode's first, and `info` says how the old one ended.
    Actions outside the space are not checked (traced code cannot raise).
    """

    def __init__(self, problem: Problem, booleans: str = "multibinary") -> None:
        self.problem = problem
        self.observations = observation_layout(problem)
        self.actions = action_layout(problem, booleans)
        self.model = compile_model(problem.model)
        self.lifted = LiftedActions(problem.model, self.actions, self.model.action_defaults)
        self.observation_names = self.observations.names
        self._low = np.asarray(self.observations.space.low, dtype=np.float32)
        self._high = np.asarray(self.observations.space.high, dtype=np.float32)
        self._shapeable = all(name in self.model.initial for name in FLUENTS)

    @property
    def unwrapped(self) -> "CanStorageFunctional":
        """This environment (as Gymnasium's attribute, so code reading `env.unwrapped.actions` takes either)."""
        return self

    @property
    def name(self) -> str:
        """The environment's name, as gymnax's environments state theirs."""
        return "tamp_mj/CanStorage-functional"

    def default_params(self, shaped_reward: float = 0.0) -> EnvParams:
        """The problem's instance, with the shaping term at scale `shaped_reward` (0: the domain's reward alone)."""
        if not np.isfinite(shaped_reward) or shaped_reward < 0:
            raise UsageError("shaped_reward", f"must be a finite scale >= 0, got {shaped_reward!r}")
        if shaped_reward and not self._shapeable:
            raise UsageError("shaped_reward", f"the domain lacks a fluent of {', '.join(FLUENTS)} that the shaping reads")
        return self.params_of(self.model.non_fluents, self.model.initial, self.problem.horizon, shaped_reward)

    def params_of(self, non_fluents: Fluents, initial: Fluents, horizon: int, shaped_reward: float = 0.0) -> EnvParams:
        """Parameters for another instance of the same domain and object counts (cast to the compiled dtypes)."""
        def cast(values: Fluents, like: Fluents) -> Fluents:
            return {name: jnp.asarray(values[name], like[name].dtype).reshape(like[name].shape) for name in like}

        return EnvParams(
            cast(non_fluents, self.model.non_fluents), cast(initial, self.model.initial),
            jnp.asarray(horizon, jnp.int32), jnp.asarray(shaped_reward, jnp.float64),
            jnp.asarray(self.problem.discount, jnp.float64),
        )

    # ---- gymnax's interface -----------------------------------------------------

    def reset(self, key: jax.Array, params: EnvParams) -> tuple[jax.Array, EnvState]:
        """The instance's initial state (the key is unused: can_storage starts where its instance says)."""
        state = EnvState(dict(params.initial), jnp.zeros((), jnp.int32))
        return self.observation(state), state

    def step(self, key: jax.Array, state: EnvState, action: dict, params: EnvParams) -> tuple[jax.Array, EnvState, jax.Array, jax.Array, dict[str, Any]]:
        """One step, and a reset where the episode ended: (observation, state, reward, done, info)."""
        obs, next_state, reward, done, info = self.step_env(key, state, action, params)
        reset_obs, reset_state = self.reset(key, params)
        state = jax.tree_util.tree_map(lambda r, s: jnp.where(done, r, s), reset_state, next_state)
        return jnp.where(done, reset_obs, obs), state, reward, done, info

    def step_env(self, key: jax.Array, state: EnvState, action: dict, params: EnvParams) -> tuple[jax.Array, EnvState, jax.Array, jax.Array, dict[str, Any]]:
        """One step without the reset."""
        fluents, domain_reward, terminated = self.model.step(key, state.fluents, self.lifted.lifted(action), params.non_fluents)
        time = state.time + 1
        truncated = ~terminated & (time >= params.horizon)
        reward = domain_reward
        if self._shapeable:
            shaped = shaping(state.fluents, fluents, terminated, params.non_fluents, params.discount)
            reward = reward + params.shaped_reward * shaped
        next_state = EnvState(fluents, time)
        info = {"terminated": terminated, "truncated": truncated, "goal_reached": terminated,
                "domain_reward": domain_reward, "step": time}
        return self.observation(next_state), next_state, reward, terminated | truncated, info

    def observation(self, state: EnvState) -> jax.Array:
        """The observation vector: every grounded state fluent in the layout's order, float32, clipped into the space."""
        parts = [jnp.ravel(state.fluents[name]).astype(jnp.float32) for name in self.model.state_names]
        return jnp.clip(jnp.concatenate(parts), self._low, self._high)

    def observation_space(self, params: EnvParams | None = None) -> spaces.Box:
        """The layout's Box."""
        return spaces.Box(self._low, self._high, jnp.float32)

    def action_space(self, params: EnvParams | None = None) -> spaces.Dict:
        """The layout's Dict: 'moves' and 'booleans' (MultiBinary) or 'primitive' (Discrete)."""
        space = self.actions.space
        parts: dict[str, Any] = {"moves": spaces.Box(np.asarray(space["moves"].low), np.asarray(space["moves"].high), jnp.float32)}
        if self.actions.encoding == "multibinary":
            parts["booleans"] = spaces.MultiBinary(len(self.actions.booleans))
        else:
            parts["primitive"] = spaces.Discrete(len(self.actions.booleans) + 1)
        return spaces.Dict(parts)

    @property
    def num_actions(self) -> int:
        """Boolean actions plus one (the 'primitive' count), as gymnax's discrete environments state it."""
        return len(self.actions.booleans) + 1
