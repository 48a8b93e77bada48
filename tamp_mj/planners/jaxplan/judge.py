"""Judges a plan the only way that counts: by running it in the exact RDDL simulator."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

from tamp_mj.actions import Action, boolean_parts
from tamp_mj.problem import Problem
from tamp_mj.simulator import Simulator
from tamp_mj.symbolic_state import SymbolicState

_simulators: dict[tuple[str, str], Simulator] = {}


@dataclass(frozen=True)
class Judgement:
    """Whether a plan reaches the goal, in how many steps, and how often it fired several booleans at once."""

    success: bool
    steps: int
    multi_action_steps: int


def simulator_for(problem: Problem) -> Simulator:
    """A simulator of `problem`, made once per process."""
    key = (str(problem.domain_path), str(problem.instance_path))
    if key not in _simulators:
        _simulators[key] = Simulator(problem)
    return _simulators[key]


def judge(problem: Problem, actions: Sequence[Action], state: SymbolicState | None = None, seed: int = 0) -> Judgement:
    """Executes `actions` from `state` (the initial state if None) until the goal or the plan's end."""
    simulator = simulator_for(problem)
    simulator.reset(seed)
    if state is not None:
        simulator.set_state(state)
    if simulator.state.goal_reached():
        return Judgement(True, 0, 0)
    multi = 0
    for step, action in enumerate(actions, start=1):
        multi += len(boolean_parts(action)) > 1
        if simulator.step(action).goal_reached:
            return Judgement(True, step, multi)
    return Judgement(False, len(actions), multi)


def judged(problem: Problem, actions: Sequence[Action], state: SymbolicState | None, seed: int) -> tuple[list[Action], Judgement]:
    """The judgement of `actions`, and the plan cut at the goal: steps after it never run, the episode ends there."""
    judgement = judge(problem, actions, state, seed)
    return (list(actions[: judgement.steps]) if judgement.success else list(actions)), judgement


def result_info(judgement: Judgement, optimised: Any, settings: Any) -> dict[str, Any]:
    """The PlanResult details every JaxPlan planner reports: the judgement, the training curve and the times."""
    return {
        "settings": settings,
        "success": judgement.success,
        "steps": judgement.steps if judgement.success else settings.horizon,
        "multi_action_steps": judgement.multi_action_steps,
        "curve": optimised.curve,
        "compile_seconds": optimised.compile_seconds,
        "optimise_seconds": optimised.optimise_seconds,
        "iterations": optimised.iterations,
        "first_goal_iteration": optimised.first_goal_iteration,
        "first_goal_seconds": optimised.first_goal_seconds,
    }
