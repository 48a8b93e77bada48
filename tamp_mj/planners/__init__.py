"""Planners for can_storage: each returns a PlanResult for a problem and a start state."""

from __future__ import annotations

import importlib
from typing import Any, Callable, Mapping

from tamp_mj.errors import PlannerUnavailable
from tamp_mj.planners.base import PlanResult
from tamp_mj.problem import Problem
from tamp_mj.symbolic_state import SymbolicState

Planner = Callable[[Problem, "SymbolicState | None", int, Mapping[str, Any]], PlanResult]
"""planner(problem, start state or None for the initial one, seed, options) -> PlanResult."""

# Name -> "module:function", imported only when asked for: a planner's heavy
# dependencies (JAX) load only for runs that use it.
PLANNERS: dict[str, str] = {
    "reference": "tamp_mj.planners.reference:plan_reference",
    "jaxplan": "tamp_mj.planners.tamp.planner:plan_jaxplan",
    "jaxplan-guided": "tamp_mj.planners.jaxplan.guided:plan_jaxplan",
    "jaxplan-paper": "tamp_mj.planners.jaxplan.paper:plan_jaxplan_paper",
    "random": "tamp_mj.planners.random_plan:plan_random",
}


def get_planner(name: str) -> Planner:
    """The planner registered as `name`; PlannerUnavailable if it is unknown or cannot be imported."""
    if name not in PLANNERS:
        raise PlannerUnavailable(name, f"unknown planner; choose one of {', '.join(sorted(PLANNERS))}")
    module_name, function = PLANNERS[name].split(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as error:
        if error.name == module_name:
            raise PlannerUnavailable(name, f"not available yet: {module_name} has not been written") from error
        raise PlannerUnavailable(name, f"needs the package {error.name!r}, which is not installed") from error
    if not hasattr(module, function):
        raise PlannerUnavailable(name, f"not available yet: {module_name} has no {function}()")
    return getattr(module, function)


__all__ = ["PLANNERS", "PlanResult", "Planner", "get_planner"]
