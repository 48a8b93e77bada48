"""Stochastic episodes: execute a plan open loop, or replan from the reached state every k steps."""

from __future__ import annotations

import time
from typing import Any, Mapping

from tamp_mj.errors import TampError
from tamp_mj.experiments.tasks import problem_for
from tamp_mj.simulator import Simulator


def run_episode(spec: Mapping[str, Any]) -> dict[str, Any]:
    """One seeded episode of spec['planner'] on the stochastic domain; spec['replan'] = 0 means open loop."""
    from tamp_mj.planners import get_planner

    problem = problem_for(int(spec["instance"]), str(spec.get("domain", "stochastic")))
    planner = get_planner(str(spec["planner"]))
    seed, every = int(spec["seed"]), int(spec.get("replan", 0))
    options = {k: v for k, v in spec.items() if k not in ("planner", "instance", "domain", "seed", "replan")}
    # Only the JaxPlan planners have a progress bar; the reference planner refuses options it does not have.
    if spec["planner"] != "reference":
        options["progress"] = False
    simulator = Simulator(problem, seed=seed)
    plans, planning_seconds, steps = 0, 0.0, 0
    while steps < problem.horizon:
        start = time.perf_counter()
        try:
            plan = planner(problem, simulator.state, seed + 1000 * plans, options).actions
        except TampError as error:
            return {"success": False, "steps": problem.horizon, "plans": plans, "error": str(error),
                    "planning_seconds": planning_seconds}
        planning_seconds += time.perf_counter() - start
        plans += 1
        chunk = plan[:every] if every else plan
        if not chunk:
            break
        for action in chunk:
            steps += 1
            if simulator.step(action).goal_reached:
                return {"success": True, "steps": steps, "plans": plans, "planning_seconds": planning_seconds}
            if steps >= problem.horizon:
                break
        if not every:
            break
    return {"success": False, "steps": problem.horizon, "plans": plans, "planning_seconds": planning_seconds}
