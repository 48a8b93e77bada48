"""A problem's RDDL model compiled by pyRDDLGym-jax's exact compiler, 64-bit: one sampled step of any domain file.

The tamp planner compiles the determinized model (tamp_mj.planners.tamp.compiled, its key fixed);
this is the same exact compiler with the key threaded through, so the stochastic twins sample their
noise as pyRDDLGym does, and with the domain's termination compiled beside the reward.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import jax
import jax.numpy as jnp
import numpy as np
from pyRDDLGym.core.compiler.model import RDDLLiftedModel
from pyRDDLGym_jax.core.compiler import JaxRDDLCompiler

Fluents = dict[str, jax.Array]
"""Lifted fluent arrays by name, as pyRDDLGym's `sampler.subs` holds them (one array per fluent)."""

Step = Callable[[jax.Array, Fluents, Fluents, Fluents], tuple[Fluents, jax.Array, jax.Array]]
"""step(key, state, action, non_fluents) -> (next state, reward, terminated), for one unbatched state."""


@dataclass(frozen=True)
class JaxModel:
    """One compiled step of a model, its non-fluents and initial state, and the shapes of its fluents."""

    step: Step
    non_fluents: Fluents
    initial: Fluents
    state_names: tuple[str, ...]
    action_names: tuple[str, ...]
    action_defaults: Fluents


def compile_model(model: RDDLLiftedModel, compiler_type: type = JaxRDDLCompiler) -> JaxModel:
    """The exact step of `model` (a grounded pyRDDLGym model) by `compiler_type` (pyRDDLGym-jax's exact compiler
    or a subclass of it); leaves JAX in 64-bit mode, as use64bit does."""
    compiler = compiler_type(model, use64bit=True)
    compiler.compile()
    # check_constraints compiles the termination (and logs preconditions, which raise nothing).
    transition = compiler.compile_transition(check_constraints=True)
    fls, nfls = compiler.split_fluent_nonfluent(compiler.init_values)
    template = {name: jnp.asarray(value) for name, value in fls.items()}
    state_names = tuple(model.state_fluents)
    action_names = tuple(model.action_fluents)
    params = dict(compiler.model_aux["params"])

    def step(key: jax.Array, state: Fluents, action: Fluents, non_fluents: Fluents) -> tuple[Fluents, jax.Array, jax.Array]:
        fluents = dict(template)
        fluents.update(state)
        out, log, _ = transition(key, dict(action), fluents, non_fluents, params)
        return {name: out[name] for name in state_names}, log["reward"], log["termination"]

    return JaxModel(
        step=step,
        non_fluents={name: jnp.asarray(value) for name, value in nfls.items()},
        initial={name: jnp.asarray(np.asarray(fls[name])) for name in state_names},
        state_names=state_names,
        action_names=action_names,
        action_defaults={name: jnp.asarray(np.asarray(fls[name])) for name in action_names},
    )


def model_values(model: RDDLLiftedModel) -> tuple[Fluents, Fluents]:
    """The non-fluents and the initial state of `model` as the compiled step takes them (for a second instance of one size)."""
    from pyRDDLGym.core.compiler.initializer import RDDLValueInitializer

    values = RDDLValueInitializer(model).initialize()
    non_fluents = {name: jnp.asarray(np.asarray(values[name])) for name in model.non_fluents}
    initial = {name: jnp.asarray(np.asarray(values[name])) for name in model.state_fluents}
    return non_fluents, initial

