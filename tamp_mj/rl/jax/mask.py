"""Action masking: the primitives whose preconditions hold, read off the model itself.

A primitive is available in a state when stepping it in the model's *possible* outcome changes some
state fluent: every Normal draw at its mean and every Bernoulli draw true wherever its probability
is above 0. In the deterministic domains that is the step itself; in the stochastic twins it is the
step the action intends (a move whose intended target is blocked or off the shelf, a pick-up whose
conditions fail, a put-down of no held can, a change-shelf from the safe position's wrong side are
all no-ops and masked). Nothing here names a fluent or an action: the rule is the domain's own.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from pyRDDLGym_jax.core.compiler import JaxRDDLCompiler

from tamp_mj.jax_model import Fluents, compile_model
from tamp_mj.planners.tamp.determinize import MostLikelyOutcome
from tamp_mj.rl.jax.primitives import PrimitiveTable


class PossibleOutcome(MostLikelyOutcome, JaxRDDLCompiler):
    """pyRDDLGym-jax's exact compiler with each draw at its mean (Normal) or true where it can be (Bernoulli, p > 0)."""

    def _jax_random(self, expr, aux):
        if expr.etype[1] == "Bernoulli":
            return self._most_likely(expr, aux, lambda p: p > 0)
        return super()._jax_random(expr, aux)


class PrimitiveMask:
    """mask(state, non_fluents) -> one bool per primitive of `table`: whether it changes the state."""

    def __init__(self, env, table: PrimitiveTable) -> None:
        self.model = compile_model(env.problem.model, PossibleOutcome)
        self.lifted = env.lifted
        self.table = table

    def __call__(self, state: Fluents, non_fluents: Fluents) -> jax.Array:
        key = jax.random.PRNGKey(0)  # the possible outcome draws nothing

        def changes(choice: jax.Array) -> jax.Array:
            following, _, _ = self.model.step(key, state, self.lifted.lifted(self.table.action(choice)), non_fluents)
            return jnp.any(jnp.stack([jnp.any(following[name] != state[name]) for name in self.model.state_names]))

        return jax.vmap(changes)(jnp.arange(self.table.n))
