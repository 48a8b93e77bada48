"""The random planner: the yardstick row of every planner table."""

from __future__ import annotations

import numpy as np

from tamp_mj import Simulator, load_problem
from tamp_mj.pipeline import is_concurrent
from tamp_mj.planners import get_planner
from tamp_mj.planners.random_plan import random_actions


def test_a_sequential_random_plan_takes_one_primitive_a_step_and_a_concurrent_one_several():
    sequential, concurrent = load_problem(2, "deterministic"), load_problem(2, "concurrent")
    one = random_actions(sequential, np.random.default_rng(0), 50)
    many = random_actions(concurrent, np.random.default_rng(0), 50)
    assert not is_concurrent(sequential) and is_concurrent(concurrent)
    # One boolean, or the move (every real action) alone.
    assert all(list(a.values()) == [True] or set(a) == {"move_x", "move_y"} for a in one)
    assert {len(a) for a in one} == {1, 2}
    assert sum(sum(v is True for v in a.values()) > 1 for a in many) > 25


def test_the_random_planner_is_seeded_and_its_success_is_the_plan_run_in_pyrddlgym():
    problem = load_problem(2, "concurrent")
    planner = get_planner("random")
    results = [planner(problem, None, seed, {"progress": False}) for seed in range(6)]
    assert [r.actions for r in results] == [planner(problem, None, s, {}).actions for s in range(6)]
    for result in results:
        simulator = Simulator(problem)
        rewards = [simulator.step(action).reward for action in result.actions]
        assert result.info["success"] == (bool(rewards) and rewards[-1] > 0)
        assert result.info["steps"] == len(result.actions) <= 200
