"""What one run of a sweep does: plan with a JaxPlan planner and judge the plan in the exact simulator."""

from __future__ import annotations

import functools
from typing import Any, Mapping

from tamp_mj.problem import Problem, load_problem

# A stored training curve keeps at most this many points.
CURVE_POINTS = 50

# The per-run keys of a planner's info that a record keeps.
KEPT = (
    "success", "steps", "multi_action_steps", "compile_seconds", "optimise_seconds",
    "iterations", "first_goal_iteration", "first_goal_seconds", "skeleton_steps", "init",
)


@functools.lru_cache(maxsize=16)
def problem_for(instance: int, domain: str) -> Problem:
    """The problem of a paper instance, loaded once per worker."""
    return load_problem(instance, domain)


def _summary(info: Mapping[str, Any]) -> dict[str, Any]:
    record = {key: info[key] for key in KEPT if key in info}
    curve = list(info.get("curve", []))
    stride = max(1, len(curve) // CURVE_POINTS)
    record["curve"] = [[p["iteration"], round(p["test_return"], 4), round(p["train_return"], 6)] for p in curve[::stride]]
    return record


def plan_once(spec: Mapping[str, Any]) -> dict[str, Any]:
    """Plans once from the initial state with spec['planner'] and the spec's settings, then judges the plan."""
    from tamp_mj.planners import get_planner

    problem = problem_for(int(spec["instance"]), str(spec["domain"]))
    options = {k: v for k, v in spec.items() if k not in ("planner", "instance", "domain", "seed")}
    options["progress"] = False
    result = get_planner(str(spec["planner"]))(problem, None, int(spec["seed"]), options)
    return _summary(result.info)
