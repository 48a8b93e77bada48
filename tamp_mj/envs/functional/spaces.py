"""gymnax-style spaces of the functional environment: each samples from a JAX key and checks an element under jit."""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np


@dataclass(frozen=True)
class Box:
    """Reals between `low` and `high` (arrays of the space's shape)."""

    low: np.ndarray
    high: np.ndarray
    dtype: jnp.dtype = jnp.float32

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(np.shape(self.low))

    def sample(self, key: jax.Array) -> jax.Array:
        """A uniform element."""
        return jax.random.uniform(key, self.shape, self.dtype, jnp.asarray(self.low), jnp.asarray(self.high))

    def contains(self, x: jax.Array) -> jax.Array:
        """Whether `x` lies in the box."""
        return jnp.all((x >= self.low) & (x <= self.high))


@dataclass(frozen=True)
class Discrete:
    """The integers 0 to n - 1."""

    n: int
    shape: tuple[int, ...] = ()
    dtype: jnp.dtype = jnp.int32

    def sample(self, key: jax.Array) -> jax.Array:
        """A uniform element."""
        return jax.random.randint(key, (), 0, self.n, self.dtype)

    def contains(self, x: jax.Array) -> jax.Array:
        """Whether `x` is one of the integers."""
        return (x >= 0) & (x < self.n)


@dataclass(frozen=True)
class MultiBinary:
    """Vectors of n bits."""

    n: int
    dtype: jnp.dtype = jnp.int8

    @property
    def shape(self) -> tuple[int, ...]:
        return (self.n,)

    def sample(self, key: jax.Array) -> jax.Array:
        """Each bit uniform and independent."""
        return jax.random.bernoulli(key, 0.5, (self.n,)).astype(self.dtype)

    def contains(self, x: jax.Array) -> jax.Array:
        """Whether every entry of `x` is 0 or 1."""
        return jnp.all((x == 0) | (x == 1))


@dataclass(frozen=True)
class Dict:
    """A dict of spaces; an element is a dict of their elements."""

    spaces: dict

    def sample(self, key: jax.Array) -> dict:
        """Each part sampled with its own key."""
        keys = jax.random.split(key, len(self.spaces))
        return {name: space.sample(k) for (name, space), k in zip(self.spaces.items(), keys)}

    def contains(self, x: dict) -> jax.Array:
        """Whether every part lies in its space."""
        return jnp.all(jnp.stack([space.contains(x[name]) for name, space in self.spaces.items()]))
