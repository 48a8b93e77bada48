"""The learner's progress reward: paid when an episode's potential reaches a new high, so it cannot be farmed by cycling.

The goal is `exists ?s forall ?c on-shelf(?c, ?s)`: every can on one shelf. The potential counts, in
cans, how far a state has come toward it, each can that is not yet on the fullest shelf through the
stages a delivery passes:

    cans on the fullest shelf
    + a held can:  HELD, + CARRIED once the working shelf is a fullest one, + ENTERED once extended onto it
    + a free arm:  the best can to fetch (one on a shelf that is not the unique fullest):
                   SHELF once the working shelf is its shelf, + ENTERED once extended onto it,
                   + CLOSE * (1 - distance from the tip to it / the shelf's diagonal) there

Every stage is worth the same whatever the number of cans (the environments' potential,
tamp_mj.envs.reward, divides the can terms by the number of cans but not its approach term, so on
instance 1's five cans a pick-up raised it by 0.01 and standing nearer a can by up to 0.1; PPO
learned to approach and never to pick up). A delivered can leaves the free arm's stage at 0, so
delivering is worth 1 - HELD - CARRIED - ENTERED and the next fetch starts from there.

The reward is `scale * (potential - best potential so far in the episode)` whenever that is
positive. It is not potential-based in Ng et al.'s sense (a telescoping difference): such a term
gave PPO here almost no signal once its value function had learned the potential. It prefers routes
of rising potential, so it can change which policies are optimal; success is judged on the domain's
goal alone, which pays 1 as well.
"""

from __future__ import annotations

import jax.numpy as jnp

from tamp_mj.envs.functional.shaping import tip_offsets
from tamp_mj.jax_model import Fluents

HELD = 0.5
"""Cans: a can in the hand."""

CARRIED = 0.2
"""Cans: a held can at a fullest shelf (its working shelf)."""

ENTERED = 0.1
"""Cans: the arm extended onto the shelf a held can goes to, or onto the shelf of the can to fetch."""

SHELF = 0.2
"""Cans: a free arm at the shelf of a can to fetch."""

CLOSE = 0.1
"""Cans: a free arm extended onto the shelf of the can to fetch, its tip at the can; 0 a shelf's diagonal away."""


def learner_potential(state: Fluents, nf: Fluents) -> jnp.ndarray:
    """How far `state` has come toward the goal, in cans (between 0 and the number of cans)."""
    on_shelf = state["on-shelf"]  # (cans, shelves)
    counts = jnp.sum(on_shelf, axis=0)
    most = jnp.max(counts)
    fullest = counts == most
    working = state["working-shelf"]
    held = jnp.any(state["holding"])
    # The domain's own safe-position test, negated: the tip is at SAFE_POSITION_Y or on a shelf (MIN_Y and beyond).
    entered = ~(state["y_position_a"] < 0.5 * (nf["MIN_Y"] + nf["SAFE_POSITION_Y"]))
    at_fullest = jnp.any(fullest & working)
    carrying = HELD + (CARRIED + ENTERED * entered) * at_fullest

    unique_fullest = jnp.sum(fullest) == 1
    to_fetch = jnp.any(on_shelf & ~(fullest & unique_fullest)[None, :], axis=1)
    here = to_fetch & jnp.any(on_shelf & working[None, :], axis=1)
    reach = jnp.hypot(nf["MAX_X"] - nf["MIN_X"], nf["MAX_Y"] - nf["MIN_Y"])
    distance = jnp.hypot(*tip_offsets(state, nf))
    close = jnp.max(jnp.where(here, 1.0 - jnp.minimum(distance, reach) / reach, 0.0))
    fetching = jnp.where(jnp.any(here), SHELF + entered * (ENTERED + CLOSE * close), 0.0)
    return most + jnp.where(held, carrying, fetching)
