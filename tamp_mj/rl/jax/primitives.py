"""The learners' Discrete space of single primitives (tamp_mj.rl.primitives) as a table of the functional environment's actions."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from tamp_mj.rl.primitives import primitives


class PrimitiveTable:
    """Action i of Discrete(n) is the i-th primitive, as the 'discrete' action layout encodes it."""

    def __init__(self, env) -> None:
        layout = env.unwrapped.actions
        if layout.encoding != "discrete":
            raise ValueError("the primitive table encodes into the 'discrete' action layout")
        self.primitives = primitives(env)
        encoded = [layout.encode(p) for p in self.primitives]
        self.moves = jnp.asarray(np.stack([e["moves"] for e in encoded]))
        self.index = jnp.asarray(np.array([e["primitive"] for e in encoded], dtype=np.int32))

    @property
    def n(self) -> int:
        """How many primitives there are."""
        return len(self.primitives)

    def action(self, choice: jax.Array) -> dict:
        """The environment's action for primitive `choice` (traced)."""
        return {"moves": self.moves[choice], "primitive": self.index[choice]}
