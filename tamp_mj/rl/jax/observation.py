"""What PPO-jax's network sees: the environment's observation, observed non-fluents, each can's offset from the tip, and the action mask.

    environment's vector (every state fluent) | observed non-fluents | (dx, dy) per can | mask bit per primitive

The offsets are `x_position_c + SIZE_X_c / 2 - (x_position_a + SIZE_X_a / 2)` and `y_position_c -
y_position_a`, what a pick-up tests, so the network need not learn to subtract two inputs; they are
computed from the same fluents, so the observation holds nothing the state does not. The mask
(tamp_mj.rl.jax.mask) comes last, and the network gives masked primitives no probability. The same
function serves training (from the functional environment's state) and evaluation (from the
Gymnasium environments' observation vector, decoded into fluents).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from tamp_mj.envs.functional.env import EnvState
from tamp_mj.envs.functional.shaping import tip_offsets
from tamp_mj.envs.spaces import move_bound
from tamp_mj.jax_model import Fluents
from tamp_mj.rl.jax.mask import PrimitiveMask
from tamp_mj.rl.jax.primitives import PrimitiveTable


class LearnerObservation:
    """observe(state, non_fluents) -> the network's input vector (float32); `low` and `high` bound each entry."""

    def __init__(self, env, table: PrimitiveTable, observed: tuple[str, ...] = (), masked: bool = True) -> None:
        self.env = env
        self.observed = observed
        self.mask = PrimitiveMask(env, table) if masked else None
        self.actions = table.n
        nf = env.model.non_fluents
        box = env.observation_space()
        extra = sum(int(np.size(nf[name])) for name in observed)
        cans = int(np.size(env.model.initial["x_position_c"]))
        # An offset is at most the shelf's width in x and the run from the safe position to the back edge in y;
        # 2 units more is slack (the bound only scales the input).
        reach = float(max(nf["MAX_X"] - nf["MIN_X"], nf["MAX_Y"] - nf["SAFE_POSITION_Y"])) + 2.0
        masks = self.actions if masked else 0
        # An observed non-fluent (a can's size) lies between 0 and the shelf's longer side.
        self.low = tuple(float(v) for v in box.low) + (0.0,) * extra + (-reach,) * (2 * cans) + (0.0,) * masks
        self.high = tuple(float(v) for v in box.high) + (move_bound(env.problem),) * extra + (reach,) * (2 * cans) + (1.0,) * masks
        self._fluents = [(name, tuple(np.shape(env.model.initial[name])), env.model.initial[name].dtype)
                         for name in env.model.state_names]

    @property
    def size(self) -> int:
        """Entries of the network's input."""
        return len(self.low)

    def __call__(self, state: Fluents, nf: Fluents) -> jax.Array:
        """The input vector of one (unbatched) state."""
        parts = [self.env.observation(EnvState(state, jnp.zeros((), jnp.int32)))]
        parts += [jnp.ravel(nf[name]).astype(jnp.float32) for name in self.observed]
        parts += [offset.astype(jnp.float32) for offset in tip_offsets(state, nf)]
        if self.mask is not None:
            parts.append(self.mask(state, nf).astype(jnp.float32))
        return jnp.concatenate([jnp.ravel(p) for p in parts])

    def fluents(self, observation: jax.Array) -> Fluents:
        """The state fluents of an environment observation vector (the Gymnasium environments' or the functional one's)."""
        state, start = {}, 0
        for name, shape, dtype in self._fluents:
            size = int(np.prod(shape))
            values = observation[start:start + size].reshape(shape)
            state[name] = (values > 0.5) if dtype == jnp.bool_ else values.astype(dtype)
            start += size
        return state
