"""What PPO-jax learns on: the functional environment behind the primitive table, with the progress reward and a pool of instances."""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from tamp_mj.envs.functional import CanStorageFunctional, EnvParams, EnvState
from tamp_mj.rl.jax.observation import LearnerObservation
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
    (tamp_mj.rl.jax.progress); the episode is truncated after `horizon` steps. The observation is
    tamp_mj.rl.jax.observation's: the environment's, the non-fluents named in `observed` (the ones a
    pool's instances vary), each can's offset from the tip and, if `masked`, the action mask.
    """

    def __init__(self, env: CanStorageFunctional, pool: EnvParams, progress: float, horizon: int,
                 observed: tuple[str, ...] = (), masked: bool = True) -> None:
        self.env = env
        self.table = PrimitiveTable(env)
        self.observation = LearnerObservation(env, self.table, observed, masked)
        self.pool = pool._replace(horizon=jnp.full_like(pool.horizon, horizon))
        self.size = int(pool.horizon.shape[0])
        self.progress = progress

    def params(self, index: jax.Array) -> EnvParams:
        """The pool's instance `index`."""
        return jax.tree_util.tree_map(lambda x: x[index], self.pool)

    def reset(self, key: jax.Array) -> tuple[jax.Array, TaskState]:
        """A new episode on an instance drawn from the pool."""
        state = self._start(key)
        return self.observe(state), state

    def observe(self, state: TaskState) -> jax.Array:
        """The network's input in `state`."""
        return self.observation(state.env.fluents, self.params(state.instance).non_fluents)

    def _start(self, key: jax.Array) -> TaskState:
        index = jax.random.randint(key, (), 0, self.size)
        params = self.params(index)
        _, state = self.env.reset(key, params)
        return TaskState(state, index, learner_potential(state.fluents, params.non_fluents))

    def step(self, key: jax.Array, state: TaskState, choice: jax.Array):
        """One step with primitive `choice`, the progress reward added, and a new episode where this one ended."""
        params = self.params(state.instance)
        step_key, reset_key = jax.random.split(key)
        _, env_state, reward, done, info = self.env.step_env(step_key, state.env, self.table.action(choice), params)
        value = learner_potential(env_state.fluents, params.non_fluents)
        reward = reward + self.progress * jnp.maximum(value - state.best, 0.0) * ~info["terminated"]
        following = TaskState(env_state, state.instance, jnp.maximum(value, state.best))
        state = jax.tree_util.tree_map(lambda r, s: jnp.where(done, r, s), self._start(reset_key), following)
        return self.observe(state), state, reward, done, info
