"""Whether an arm can realise a plan: every primitive of it, as the domain predicts it, within the arm's limits;
and a planner asked again until its plan is one the arm can realise."""

from __future__ import annotations

import time
from typing import Any, Mapping, Sequence

from tamp_mj.actions import Action, describe
from tamp_mj.arms.limits import limits_of
from tamp_mj.errors import PreconditionError
from tamp_mj.pipeline import is_concurrent, predicted_parts
from tamp_mj.planners import Planner, PlanResult
from tamp_mj.problem import Problem
from tamp_mj.simulator import Simulator
from tamp_mj.symbolic_state import SymbolicState

PLAN_ATTEMPTS = 12
"""How many seeds a planner is given for a plan the arm can realise. The planners know the domain, not the arm's
body: measured on the paper's four instances with the Jaco, `jaxplan`'s plans of seeds 0-11 are refused
(a can carried within the fingers' reach of another) for 0, 4, 0 and 9 of the 12 seeds on instances 0-3;
on instance 3 the first realisable one is seed 4's."""

SEEDS = 2**32
"""Planner seeds wrap around here: JAX's random keys take 32-bit seeds."""


def check_plan(problem: Problem, plan: Sequence[Action], arm: str, seed: int = 0, start: SymbolicState | None = None) -> None:
    """Raises PreconditionError naming the first step, its action, the fluent it breaks and the reason if `arm`
    cannot realise it; the domain predicts the steps from `start` (the instance's initial state if None) with
    `seed`'s noise, as the executor does. The check ends at a step the domain rejects (a malformed action, or
    one pyRDDLGym refuses): that is no limit of the arm's, and the executor reports it when it comes to it."""
    limits = limits_of(arm)
    simulator = Simulator(problem, seed=seed)
    if start is not None:
        simulator.set_state(start)
    concurrent = is_concurrent(problem)
    for index, action in enumerate(plan):
        before = simulator.state
        try:
            transition = simulator.step(action)
        except PreconditionError:
            return
        parts = predicted_parts(problem, before, action, transition) if concurrent else []
        pairs = [(part.before, part.transition.state) for part in parts] or [(before, transition.state)]
        for start_state, end_state in pairs:
            violation = limits.step_violation(problem, start_state, end_state)
            if violation is not None:
                fluent, reason = violation
                raise PreconditionError(index, describe(action), f"{fluent}: {reason}")


def plan_for_arm(planner: Planner, problem: Problem, arm: str, state: SymbolicState | None, seed: int,
                 options: Mapping[str, Any], noise_seed: int = 0, attempts: int = PLAN_ATTEMPTS) -> PlanResult:
    """`planner`'s plan from `state` that `arm` can realise: while the arm's limits refuse its plan, the planner
    is asked again with the next seed, up to `attempts` plans, or until it returns a plan it returned before (a
    deterministic planner). If every plan is refused, the last one is returned and the mirror reports the step
    the arm cannot do. info['arm_limits'] records the refusals and the seed of the plan returned."""
    if attempts < 1:
        raise ValueError(f"attempts: {attempts}; a planner must be asked at least once")
    started = time.perf_counter()
    refused: list[str] = []
    tried: list[list[Action]] = []
    for attempt in range(attempts):
        planner_seed = (seed + attempt) % SEEDS
        result = planner(problem, state, planner_seed, dict(options))
        try:
            check_plan(problem, result.actions, arm, noise_seed, state)
            realisable = True
            break
        except PreconditionError as refusal:
            realisable = False
            refused.append(str(refusal))
            if result.actions in tried:
                break
            tried.append(result.actions)
    result.info["arm_limits"] = {"arm": arm, "realisable": realisable, "planner_seed": planner_seed, "refused": refused}
    result.plan_seconds = time.perf_counter() - started
    return result
