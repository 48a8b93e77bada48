"""tamp_mj.envs.reward's potential, traced: the same potential-based shaping for the functional environment."""

from __future__ import annotations

import jax.numpy as jnp

from tamp_mj.envs.reward import APPROACH_CREDIT, HELD_CREDIT
from tamp_mj.jax_model import Fluents

FLUENTS = ("on-shelf", "holding", "working-shelf", "x_position_a", "y_position_a", "x_position_c", "y_position_c")
"""The state fluents the potential reads (every shipped can_storage domain declares them)."""


def tip_offsets(state: Fluents, nf: Fluents) -> tuple[jnp.ndarray, jnp.ndarray]:
    """Each can's offset from the arm's tip, (x, y) per can: centre to centre along x, front edge to tip along y,
    what a pick-up tests."""
    tip_x = state["x_position_a"] + 0.5 * nf["SIZE_X_a"]
    return state["x_position_c"] + 0.5 * nf["SIZE_X_c"] - tip_x, state["y_position_c"] - state["y_position_a"]


def potential(state: Fluents, nf: Fluents) -> jnp.ndarray:
    """How far `state` has come toward the goal: tamp_mj.envs.reward.potential on lifted fluent arrays."""
    on_shelf = state["on-shelf"]  # (cans, shelves)
    counts = jnp.sum(on_shelf, axis=0)
    most = jnp.max(counts)
    held = jnp.any(state["holding"])
    cans = on_shelf.shape[0]
    value = (most + HELD_CREDIT * held) / max(1, cans)
    safe_limit = 0.5 * (nf["MIN_Y"] + nf["SAFE_POSITION_Y"])
    on_a_shelf = ~(state["y_position_a"] < safe_limit)
    fullest = counts == most
    working = state["working-shelf"]
    off_fullest = (jnp.sum(fullest) > 1) | ~jnp.any(fullest & working)
    reach = jnp.hypot(nf["MAX_X"] - nf["MIN_X"], nf["MAX_Y"] - nf["MIN_Y"])
    distances = jnp.hypot(*tip_offsets(state, nf))
    here = jnp.any(on_shelf & working[None, :], axis=1)
    nearest = jnp.min(jnp.where(here, distances, reach))
    approach = APPROACH_CREDIT * (1.0 - nearest / reach)
    return value + jnp.where(~held & on_a_shelf & off_fullest, approach, 0.0)


def shaping(before: Fluents, after: Fluents, terminal: jnp.ndarray, nf: Fluents, discount: float) -> jnp.ndarray:
    """The shaping term of one step, unscaled: discount * potential(after) - potential(before), potential(terminal) = 0."""
    following = jnp.where(terminal, 0.0, potential(after, nf))
    return discount * following - potential(before, nf)
