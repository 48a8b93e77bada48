"""pyRDDLGym's simulator of a can_storage problem, stepping symbolic states."""

from __future__ import annotations

import copy
from typing import Mapping

import numpy as np
from pyRDDLGym.core.compiler.model import RDDLPlanningModel
from pyRDDLGym.core.env import RDDLEnv

from tamp_mj import interrupts
from tamp_mj.actions import Action, action_kinds, boolean_parts, condition, condition_holds, describe, validated
from tamp_mj.errors import PreconditionError
from tamp_mj.pipeline import is_concurrent, unapplied_parts
from tamp_mj.problem import Problem
from tamp_mj.symbolic_state import SymbolicState
from tamp_mj.transition import Transition
from tamp_mj.validation import check_state


class Simulator:
    """Steps a problem's exact RDDL dynamics in pyRDDLGym, from any symbolic state."""

    def __init__(self, problem: Problem, seed: int = 0) -> None:
        self.problem = problem
        # The problem's model is already parsed and validated; the environment reuses it.
        self.env = RDDLEnv(problem.model, None)
        self.action_kinds = action_kinds(problem.model)
        self.concurrent = is_concurrent(problem)
        self.steps = 0
        self.reset(seed)

    def reset(self, seed: int | None = None) -> SymbolicState:
        """Returns to the instance's initial state; a seed restarts the noise."""
        self.env.reset(seed=seed)
        self.steps = 0
        return self.state

    @property
    def state(self) -> SymbolicState:
        """The current symbolic state."""
        return SymbolicState.from_fluents(self.env.sampler.subs, self.problem.shelves, self.problem.cans)

    def set_state(self, state: SymbolicState) -> None:
        """Makes `state` the current state, for replanning from where physics is; StateError, and nothing
        changed, if it breaks a rule every instance obeys."""
        check_state(self.problem, state)
        self.env.sampler.subs.update(state.to_fluents(self.problem.shelves, self.problem.cans))
        self.env.done = False

    def check(self, action: object) -> Action:
        """`action` with its values typed; PreconditionError naming the action if the domain has no such
        action, a value has the wrong type, or a number is not finite."""
        return validated(action, self.action_kinds, self.steps)

    def step(self, action: Mapping[str, bool | float], strict: bool = False) -> Transition:
        """Applies one step. A malformed action raises and changes nothing; so, with `strict`, does an
        action that would do nothing."""
        action = self.check(action)
        sampler = self.env.sampler
        saved = (copy.deepcopy(sampler.subs), self.env.done, self.env.timestep, sampler.rng.bit_generator.state)
        self.env.done = False
        try:
            _, reward, terminated, _, _ = self.env.step(dict(action))
        except Exception as error:
            self._restore(saved)
            interrupts.raise_hidden(error)
            raise PreconditionError(self.steps, describe(action), f"pyRDDLGym rejected the action: {error}") from error
        fluents = {name: np.copy(value) for name, value in sampler.subs.items()}
        applied = _applied(action, fluents, self.env.model, self.concurrent)
        if strict and applied is not True:
            self._restore(saved)
            raise PreconditionError(self.steps, describe(action), applied)
        self.steps += 1
        return Transition(self.state, float(reward), bool(terminated), applied is True, fluents)

    def _restore(self, saved: tuple) -> None:
        subs, done, timestep, rng_state = saved
        self.env.sampler.subs.clear()
        self.env.sampler.subs.update(subs)
        self.env.done, self.env.timestep = done, timestep
        self.env.sampler.rng.bit_generator.state = rng_state


def _applied(action: Mapping[str, bool | float], fluents: Mapping[str, np.ndarray], model: RDDLPlanningModel,
             concurrent: bool) -> bool | str:
    """True if the step took effect, else the reason it did not, naming the domain's fluent."""
    if concurrent:
        # Each part of a concurrent step must have applied.
        failed = unapplied_parts(action, fluents, model)
        return f"{', '.join(failed)} false in this concurrent step" if failed else True
    booleans = boolean_parts(action)
    if len(booleans) > 1:
        return f"{len(booleans)} boolean actions at once ({', '.join(booleans)}): the domain makes that a no-op"
    if booleans:
        return True if condition_holds(model, fluents, booleans[0]) else f"{condition(booleans[0])} is false"
    for axis in ("x", "y"):
        if float(action.get(f"move_{axis}", 0.0)) != 0.0 and bool(fluents[f"break_{axis}"]):
            return f"break_{axis} is true: the move leaves the shelf or sweeps through a can"
    return True
