"""The actor-critic: two tanh MLPs (policy logits over the primitives, state value) on the observation scaled to [-1, 1],
masked primitives (the input's last entries, tamp_mj.rl.jax.observation) given no probability."""

from __future__ import annotations

from typing import Sequence

import flax.linen as nn
import jax
import jax.numpy as jnp
import numpy as np


MASKED_LOGIT = -1e9
"""The logit of a masked primitive: no probability, and no NaN if every primitive were masked."""


class ActorCritic(nn.Module):
    """Separate policy and value networks of `hidden` units per layer; the observation box scales the input."""

    actions: int
    low: Sequence[float]
    high: Sequence[float]
    hidden: Sequence[int] = (64, 64)
    masked: bool = False
    """Whether the input ends with one availability bit per primitive."""

    @nn.compact
    def __call__(self, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        low, high = jnp.asarray(np.asarray(self.low), jnp.float32), jnp.asarray(np.asarray(self.high), jnp.float32)
        x = 2.0 * (obs.astype(jnp.float32) - low) / (high - low) - 1.0
        init = nn.initializers.orthogonal(np.sqrt(2))
        pi, v = x, x
        for width in self.hidden:
            pi = nn.tanh(nn.Dense(width, kernel_init=init)(pi))
            v = nn.tanh(nn.Dense(width, kernel_init=init)(v))
        logits = nn.Dense(self.actions, kernel_init=nn.initializers.orthogonal(0.01))(pi)
        if self.masked:
            logits = jnp.where(obs[..., -self.actions:] > 0.5, logits, MASKED_LOGIT)
        value = nn.Dense(1, kernel_init=nn.initializers.orthogonal(1.0))(v)
        return logits, value[..., 0]
