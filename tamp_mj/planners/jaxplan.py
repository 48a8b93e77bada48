"""Skeleton-guided JaxPlan, tamp_mj's 'jaxplan' planner: a discrete skeleton fixes the boolean actions, JaxPlan finds the moves."""

from __future__ import annotations

import functools
from typing import Any, Mapping

from tamp_mj.planners.base import PlanResult
from tamp_mj.planners.jaxplan_backprop import compiled_planner, optimise, plan_actions
from tamp_mj.planners.jaxplan_judge import judge
from tamp_mj.planners.jaxplan_settings import load_settings
from tamp_mj.planners.jaxplan_skeleton import JaxSkeletonPlan, skeleton_from_plan
from tamp_mj.planners.reference import reference_plan
from tamp_mj.problem import Problem, load_problem
from tamp_mj.symbolic_state import SymbolicState

DEFAULT_CONFIG = "jaxplan"

# Once a plan reaches the goal in the exact model, a few more iterations let the moves settle.
PATIENCE = 10

# 'reference' starts the moves at the skeleton source's own moves; 'cold' starts them
# near zero, so JaxPlan must find every move by itself (it does on instances 0 and 2 only).
DEFAULT_INIT = "reference"

# In the stochastic domain a move lands with noise of standard deviation 1: a
# replanning loop that chased the exact target would never stop moving. A
# correction this small is skipped, since the pick-up window is 1 wide.
STOCHASTIC_TOLERANCE = 0.4


def _deterministic(problem: Problem) -> Problem:
    """The problem's deterministic twin: a skeleton is searched without noise, the moves are optimised with it."""
    return _twin(str(problem.instance_path)) if problem.stochastic else problem


@functools.lru_cache(maxsize=8)
def _twin(instance_path: str) -> Problem:
    return load_problem(instance_path, "deterministic")


def plan_jaxplan(
    problem: Problem, state: SymbolicState | None = None, seed: int = 0, options: Mapping[str, Any] | None = None
) -> PlanResult:
    """Plans with skeleton-guided JaxPlan from `state` (the initial state if None)."""
    options = dict(options or {})
    settings = load_settings(options.get("config", DEFAULT_CONFIG)).with_options(options)
    tolerance = float(options.get("tolerance", STOCHASTIC_TOLERANCE if problem.stochastic else 0.0))
    skeleton = skeleton_from_plan(problem, reference_plan(_deterministic(problem), state), settings.horizon, tolerance)
    compiled = compiled_planner(problem, settings, plan=lambda s: JaxSkeletonPlan(), tag="skeleton")
    warm = str(options.get("init", DEFAULT_INIT)) == "reference"
    optimised = optimise(
        compiled, state, seed,
        guess=skeleton.warm_start(0.5 * problem.epsilon) if warm else None,
        patience=int(options.get("patience", PATIENCE)),
        progress=bool(options.get("progress", True)),
        extra_hyperparams=skeleton.hyperparams(),
    )
    actions = plan_actions(compiled, optimised, state)
    verdict = judge(problem, actions, state, seed)
    kept = actions[: verdict.steps] if verdict.success else actions[: skeleton.length]
    return PlanResult(
        planner="jaxplan",
        actions=kept,
        plan_seconds=optimised.compile_seconds + optimised.optimise_seconds,
        info={
            "settings": settings,
            "success": verdict.success,
            "steps": verdict.steps if verdict.success else settings.horizon,
            "skeleton_steps": skeleton.length,
            "init": "reference" if warm else "cold",
            "multi_action_steps": verdict.multi_action_steps,
            "curve": optimised.curve,
            "compile_seconds": optimised.compile_seconds,
            "optimise_seconds": optimised.optimise_seconds,
            "iterations": optimised.iterations,
            "first_goal_iteration": optimised.first_goal_iteration,
            "first_goal_seconds": optimised.first_goal_seconds,
        },
    )
