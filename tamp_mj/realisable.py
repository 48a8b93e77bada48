"""Whether an arm can realise a plan: every primitive of it, as the domain predicts it, within the arm's limits."""

from __future__ import annotations

from typing import Sequence

from tamp_mj.actions import Action, describe
from tamp_mj.errors import PreconditionError
from tamp_mj.limits import limits_of
from tamp_mj.pipeline import is_concurrent, predicted_parts
from tamp_mj.problem import Problem
from tamp_mj.simulator import Simulator


def check_plan(problem: Problem, plan: Sequence[Action], arm: str, seed: int = 0) -> None:
    """Raises PreconditionError naming the first step, its action, the fluent it breaks and the reason if `arm`
    cannot realise it; the domain predicts the steps from the instance's initial state with `seed`'s noise,
    as the executor does."""
    limits = limits_of(arm)
    simulator = Simulator(problem, seed=seed)
    concurrent = is_concurrent(problem)
    for index, action in enumerate(plan):
        before = simulator.state
        transition = simulator.step(action)
        parts = predicted_parts(problem, before, action, transition) if concurrent else []
        pairs = [(part.before, part.transition.state) for part in parts] or [(before, transition.state)]
        for start, end in pairs:
            violation = limits.step_violation(problem, start, end)
            if violation is not None:
                fluent, reason = violation
                raise PreconditionError(index, describe(action), f"{fluent}: {reason}")
