"""The learner's progress reward: paid when an episode's potential reaches a new high, so it cannot be farmed by cycling.

The environments' shaping (tamp_mj.envs.reward) is potential-based: it telescopes, which keeps the
optimal policies but gives PPO almost no signal once its value function has learned the potential
(a random walk's returns from the start differ by action by about 0.01). This reward instead pays
`scale * (potential - best so far)` whenever the potential beats the episode's best, where the
potential is the environments' plus CARRY_CREDIT for a held can on a fullest shelf (the
carry toward where the cans gather, which the environments' potential does not see). It changes
what is optimal only in preferring routes of rising potential; success is judged on the domain's goal.
"""

from __future__ import annotations

import jax.numpy as jnp

from tamp_mj.envs.functional.shaping import potential
from tamp_mj.jax_model import Fluents

CARRY_CREDIT = 0.1
"""What carrying a can on a fullest shelf is worth (a tenth of a can delivered); half as much again on that shelf."""


def learner_potential(state: Fluents, nf: Fluents) -> jnp.ndarray:
    """The environments' potential, plus credit for holding a can at a fullest shelf (more once extended onto it)."""
    counts = jnp.sum(state["on-shelf"], axis=0)
    fullest = counts == jnp.max(counts)
    held = jnp.any(state["holding"])
    at_fullest = jnp.any(fullest & state["working-shelf"])
    on_a_shelf = ~(state["y_position_a"] < 0.5 * (nf["MIN_Y"] + nf["SAFE_POSITION_Y"]))
    carry = CARRY_CREDIT * (1.0 + 0.5 * on_a_shelf) * (held & at_fullest)
    return potential(state, nf) + carry
