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


def _plan(spec: Mapping[str, Any]):
    from tamp_mj.planners import get_planner

    problem = problem_for(int(spec["instance"]), str(spec["domain"]))
    options = {k: v for k, v in spec.items() if k not in ("planner", "instance", "domain", "seed")}
    options["progress"] = False
    return problem, get_planner(str(spec["planner"]))(problem, None, int(spec["seed"]), options)


def plan_once(spec: Mapping[str, Any]) -> dict[str, Any]:
    """Plans once from the initial state with spec['planner'] and the spec's settings, then judges the plan."""
    _, result = _plan(spec)
    return _summary(result.info)


def plan_and_execute(spec: Mapping[str, Any]) -> dict[str, Any]:
    """plan_once; a goal-reaching plan of the paper's best configuration is executed in physics too.

    Does it reach the goal there with every step consistent? Only the best configuration's plans are
    executed: a plan found early in the optimisation is 150-200 steps long, 1-3 minutes in physics."""
    from tamp_mj.executor import Executor
    from tamp_mj.experiments.grids import BEST

    problem, result = _plan(spec)
    record = _summary(result.info)
    best = float(spec.get("weight", 0.0)) == BEST["weight"] and float(spec.get("lr", 0.0)) == BEST["lr"]
    if result.info["success"] and best:
        records = Executor(problem, seed=int(spec["seed"])).run(result.actions)
        record["physics"] = {
            "goal_reached": bool(records and records[-1].goal_reached),
            "steps": len(records),
            "consistent_steps": sum(r.consistent for r in records),
        }
    return record
