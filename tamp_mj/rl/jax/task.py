"""What PPO-jax learns on: the functional environment behind the primitive table, with the progress reward and a pool of instances."""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from tamp_mj.envs.functional import CanStorageFunctional, EnvParams, EnvState
from tamp_mj.rl.jax.primitives import PrimitiveTable
from tamp_mj.rl.jax.progress import learner_potential


class TaskState(NamedTuple):
    """An environment's state, the instance of the pool it plays, and the episode's best potential so far."""

    env: EnvState
    instance: jax.Array
    best: jax.Array


class LearningTask:
    """reset(key) and step(key, state, primitive) of one environment, for tamp_mj.rl.jax.ppo.

    `pool` holds one or more instances (EnvParams with a leading axis); each episode plays one drawn
    uniformly. The reward is the domain's plus `progress` times the progress reward
    (tamp_mj.rl.jax.progress); the episode is truncated after `horizon` steps. The observation is the
    environment's, followed by the non-fluents named in `observed` (the ones a pool's instances vary).
    """

    def __init__(self, env: CanStorageFunctional, pool: EnvParams, progress: float, horizon: int,
                 observed: tuple[str, ...] = ()) -> None:
        self.env = env
        self.observed = observed
        self.table = PrimitiveTable(env)
        self.pool = pool._replace(horizon=jnp.full_like(pool.horizon, horizon))
        self.size = int(pool.horizon.shape[0])
        self.progress = progress

    def params(self, index: jax.Array) -> EnvParams:
        """The pool's instance `index`."""
        return jax.tree_util.tree_map(lambda x: x[index], self.pool)

    def observe(self, obs: jax.Array, params: EnvParams) -> jax.Array:
        """The environment's observation and the observed non-fluents, one float32 vector."""
        extra = [jnp.ravel(params.non_fluents[name]).astype(jnp.float32) for name in self.observed]
        return jnp.concatenate([obs, *extra]) if extra else obs

    def reset(self, key: jax.Array) -> tuple[jax.Array, TaskState]:
        """A new episode on an instance drawn from the pool."""
        index = jax.random.randint(key, (), 0, self.size)
        params = self.params(index)
        obs, state = self.env.reset(key, params)
        return self.observe(obs, params), TaskState(state, index, learner_potential(state.fluents, params.non_fluents))

    def step(self, key: jax.Array, state: TaskState, choice: jax.Array):
        """One step with primitive `choice`, the progress reward added, and a new episode where this one ended."""
        params = self.params(state.instance)
        step_key, reset_key = jax.random.split(key)
        obs, env_state, reward, done, info = self.env.step_env(step_key, state.env, self.table.action(choice), params)
        value = learner_potential(env_state.fluents, params.non_fluents)
        reward = reward + self.progress * jnp.maximum(value - state.best, 0.0) * ~info["terminated"]
        following = TaskState(env_state, state.instance, jnp.maximum(value, state.best))
        reset_obs, reset_state = self.reset(reset_key)
        state = jax.tree_util.tree_map(lambda r, s: jnp.where(done, r, s), reset_state, following)
        return jnp.where(done, reset_obs, self.observe(obs, params)), state, reward, done, info
