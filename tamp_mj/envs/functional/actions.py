"""The Gymnasium environment's action forms (tamp_mj.envs.spaces.ActionLayout) as lifted action arrays, traced."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from pyRDDLGym.core.compiler.model import RDDLLiftedModel

from tamp_mj.envs.spaces import ActionLayout
from tamp_mj.jax_model import Fluents


class LiftedActions:
    """Reads an element of an ActionLayout's space ('moves' with 'booleans' or 'primitive') into the compiled step's action arrays.

    The layout's 'moves' and 'booleans' vectors list each action fluent's groundings in declaration
    order, the last parameter fastest, which is the C order of the fluent's lifted array: each fluent
    is a slice of a vector, reshaped.
    """

    def __init__(self, model: RDDLLiftedModel, layout: ActionLayout, defaults: Fluents) -> None:
        self.layout = layout
        self.defaults = defaults
        self.slices: dict[str, tuple[str, int, int, tuple[int, ...]]] = {}
        offsets = {"moves": 0, "booleans": 0}
        grounded: dict[str, list[str]] = {"moves": [], "booleans": []}
        for fluent in model.action_fluents:
            part = "booleans" if model.variable_ranges[fluent] == "bool" else "moves"
            shape = tuple(np.shape(defaults[fluent]))
            size = int(np.prod(shape))
            self.slices[fluent] = (part, offsets[part], size, shape)
            offsets[part] += size
            grounded[part].extend(model.variable_groundings[fluent])
        # The layout is read, not re-derived: this only checks that both agree on the order.
        if tuple(grounded["moves"]) != layout.moves or tuple(grounded["booleans"]) != layout.booleans:
            raise AssertionError("the action layout's order is not the model's declaration order")

    def bits(self, action: dict) -> jax.Array:
        """The boolean actions of a space element as one vector of bits, in the layout's order."""
        if self.layout.encoding == "multibinary":
            return jnp.asarray(action["booleans"]).reshape(-1) != 0
        index = jnp.asarray(action["primitive"])
        return jnp.arange(1, len(self.layout.booleans) + 1) == index

    def lifted(self, action: dict) -> Fluents:
        """The action arrays of a space element, in the compiled model's dtypes."""
        vectors = {"moves": jnp.asarray(action["moves"]).reshape(-1), "booleans": self.bits(action)}
        lifted = {}
        for fluent, (part, start, size, shape) in self.slices.items():
            value = vectors[part][start:start + size].reshape(shape)
            lifted[fluent] = value.astype(self.defaults[fluent].dtype)
        return lifted
