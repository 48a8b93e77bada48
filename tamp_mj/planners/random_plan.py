"""The 'random' planner: an open-loop random plan, the yardstick a planner's claim must beat.

A concurrent domain gets random concurrent steps: each grounded boolean action on with
probability 1/2 and each move drawn from N(0, 1). A sequential one gets one random primitive
a step: one of its grounded boolean actions or a move (N(0, 1) per axis), uniformly. The plan
is run open loop from the start in pyRDDLGym (noise drawn from the seed in a stochastic domain)
and cut at the step that earns the goal reward.
"""

from __future__ import annotations

import time
from typing import Any, Mapping

import numpy as np

from tamp_mj.actions import Action
from tamp_mj.pipeline import is_concurrent
from tamp_mj.planners.base import PlanResult
from tamp_mj.planners.options import REPLAN, OptionSchema, boolean, integer
from tamp_mj.problem import Problem
from tamp_mj.simulator import Simulator
from tamp_mj.symbolic_state import SymbolicState

NAME = "random"
STEPS = 200
"""The plan length: the paper's horizon, at which it counts a run as failed."""

OPTIONS = OptionSchema(NAME, {
    "steps": integer("length of the random plan", 1, 100000),
    "progress": boolean("accepted for the commands that set it; the random planner prints nothing"),
    "replan": REPLAN,
})


def random_actions(problem: Problem, rng: np.random.Generator, steps: int = STEPS) -> list[Action]:
    """A random plan of `steps` grounded actions (see the module's docstring)."""
    model = problem.model
    booleans, moves = [], []
    for name in model.ground_vars_with_values(model.action_fluents):
        kind = model.action_ranges[model.parse_grounded(name)[0]]
        (booleans if kind == "bool" else moves).append(name)
    concurrent = is_concurrent(problem)
    plan: list[Action] = []
    for _ in range(steps):
        if concurrent:
            action: dict[str, Any] = {name: True for name in booleans if rng.random() < 0.5}
            action.update({name: float(rng.normal()) for name in moves})
        else:
            choice = int(rng.integers(len(booleans) + 1))
            action = {booleans[choice]: True} if choice < len(booleans) else {name: float(rng.normal()) for name in moves}
        plan.append(action)
    return plan


@OPTIONS.planner
def plan_random(problem: Problem, state: SymbolicState | None = None, seed: int = 0,
                options: Mapping[str, Any] | None = None) -> PlanResult:
    """The registry's entry: a random plan from `state` (the initial state if None), judged open loop in pyRDDLGym."""
    started = time.perf_counter()
    steps = int(dict(options or {}).get("steps", STEPS))
    actions = random_actions(problem, np.random.default_rng(seed), steps)
    simulator = Simulator(problem, seed=seed)
    if state is not None:
        simulator.set_state(state)
    reached = None
    for step, action in enumerate(actions, start=1):
        if simulator.step(action).reward > 0:
            reached = step
            break
    kept = actions[:reached] if reached is not None else actions
    info = {"success": reached is not None, "steps": len(kept), "concurrent": is_concurrent(problem)}
    return PlanResult(NAME, kept, time.perf_counter() - started, info)
