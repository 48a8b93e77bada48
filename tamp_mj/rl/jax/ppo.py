"""Proximal policy optimisation on optax and flax, after PureJaxRL: rollouts of thousands of environments and the update, one jitted scan."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, NamedTuple

import flax.linen as nn
import jax
import jax.numpy as jnp
import optax
from flax.training.train_state import TrainState

Reset = Callable[[jax.Array], tuple[jax.Array, Any]]
"""reset(key) -> (observation, state) of one environment."""
Step = Callable[[jax.Array, Any, jax.Array], tuple[jax.Array, Any, jax.Array, jax.Array, dict]]
"""step(key, state, action index) -> (observation, state, reward, done, info) of one environment, resetting at the end."""


@dataclass(frozen=True)
class PPOConfig:
    """PPO's hyperparameters (PureJaxRL's defaults, with more environments and longer rollouts)."""

    environments: int = 1024
    rollout: int = 32
    epochs: int = 4
    minibatches: int = 8
    learning_rate: float = 3e-4
    anneal: bool = True
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip: float = 0.2
    entropy: float = 0.01
    value: float = 0.5
    max_grad_norm: float = 0.5
    hidden: tuple[int, ...] = (64, 64)
    tracked: int = 16
    """Environments whose every finished episode the learning curve records."""

    @property
    def batch(self) -> int:
        """Environment steps per update."""
        return self.environments * self.rollout


class Runner(NamedTuple):
    """What the training loop carries from one update to the next."""

    train: TrainState
    env_state: Any
    obs: jax.Array
    key: jax.Array


class Transition(NamedTuple):
    """One step of a rollout, batched over the environments."""

    obs: jax.Array
    action: jax.Array
    log_prob: jax.Array
    value: jax.Array
    reward: jax.Array
    done: jax.Array


def make_ppo(network: nn.Module, reset: Reset, step: Step, config: PPOConfig, updates: int):
    """(init(key) -> Runner, chunk(runner) -> (runner, metrics of CHUNK updates)), both jitted."""
    schedule = (optax.linear_schedule(config.learning_rate, 0.0, updates * config.epochs * config.minibatches)
                if config.anneal else config.learning_rate)
    tx = optax.chain(optax.clip_by_global_norm(config.max_grad_norm), optax.adam(schedule, eps=1e-5))
    resets = jax.vmap(reset)
    steps = jax.vmap(step)

    def init(key: jax.Array) -> Runner:
        key, net_key, env_key = jax.random.split(key, 3)
        obs, env_state = resets(jax.random.split(env_key, config.environments))
        params = network.init(net_key, obs[:1])
        return Runner(TrainState.create(apply_fn=network.apply, params=params, tx=tx), env_state, obs, key)

    def collect(runner: Runner, _):
        train, env_state, obs, key = runner
        key, act_key, step_key = jax.random.split(key, 3)
        logits, value = network.apply(train.params, obs)
        action = jax.random.categorical(act_key, logits)
        log_prob = jnp.take_along_axis(jax.nn.log_softmax(logits), action[:, None], axis=1)[:, 0]
        next_obs, env_state, reward, done, info = steps(jax.random.split(step_key, config.environments), env_state, action)
        transition = Transition(obs, action, log_prob, value, reward.astype(jnp.float32), done)
        k = config.tracked
        record = {"done": done, "goal": info["terminated"], "length": info["step"],
                  "tracked_done": done[:k], "tracked_goal": info["terminated"][:k], "tracked_length": info["step"][:k]}
        return Runner(train, env_state, next_obs, key), (transition, record)

    def advantages(transitions: Transition, last_value: jax.Array):
        def body(carry, t):
            gae, next_value = carry
            not_done = 1.0 - t.done.astype(jnp.float32)
            delta = t.reward + config.gamma * next_value * not_done - t.value
            gae = delta + config.gamma * config.gae_lambda * not_done * gae
            return (gae, t.value), gae

        _, adv = jax.lax.scan(body, (jnp.zeros_like(last_value), last_value), transitions, reverse=True)
        return adv, adv + transitions.value

    def loss(params, batch: Transition, adv: jax.Array, target: jax.Array):
        logits, value = network.apply(params, batch.obs)
        log_probs = jax.nn.log_softmax(logits)
        log_prob = jnp.take_along_axis(log_probs, batch.action[:, None], axis=1)[:, 0]
        value_clipped = batch.value + jnp.clip(value - batch.value, -config.clip, config.clip)
        value_loss = 0.5 * jnp.maximum(jnp.square(value - target), jnp.square(value_clipped - target)).mean()
        ratio = jnp.exp(log_prob - batch.log_prob)
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        policy_loss = -jnp.minimum(ratio * adv, jnp.clip(ratio, 1 - config.clip, 1 + config.clip) * adv).mean()
        entropy = -(jnp.exp(log_probs) * log_probs).sum(-1).mean()
        return policy_loss + config.value * value_loss - config.entropy * entropy, (policy_loss, value_loss, entropy)

    grad = jax.value_and_grad(loss, has_aux=True)

    def update(runner: Runner, _):
        runner, (transitions, record) = jax.lax.scan(collect, runner, None, config.rollout)
        _, last_value = network.apply(runner.train.params, runner.obs)
        adv, target = advantages(transitions, last_value)

        def epoch(carry, _):
            train, key = carry
            key, perm_key = jax.random.split(key)
            flat = jax.tree_util.tree_map(lambda x: x.reshape((config.batch,) + x.shape[2:]), (transitions, adv, target))
            order = jax.random.permutation(perm_key, config.batch)
            shuffled = jax.tree_util.tree_map(lambda x: x[order].reshape((config.minibatches, -1) + x.shape[1:]), flat)

            def minibatch(train, part):
                (total, aux), grads = grad(train.params, *part)
                return train.apply_gradients(grads=grads), (total, *aux)

            train, losses = jax.lax.scan(minibatch, train, shuffled)
            return (train, key), losses

        (train, key), losses = jax.lax.scan(epoch, (runner.train, runner.key), None, config.epochs)
        finished = record["done"].sum()
        metrics = {
            "episodes": finished, "successes": record["goal"].sum(),
            "length_sum": jnp.where(record["done"], record["length"], 0).sum(),
            "reward_mean": transitions.reward.mean(), "loss": losses[0].mean(), "entropy": losses[3].mean(),
            "tracked_done": record["tracked_done"], "tracked_goal": record["tracked_goal"],
            "tracked_length": record["tracked_length"],
        }
        return runner._replace(train=train, key=key), metrics

    return jax.jit(init), jax.jit(lambda runner: jax.lax.scan(update, runner, None, CHUNK))


CHUNK = 10
"""Updates per jitted call: the progress bar and the learning curve's wall clock advance between calls."""
