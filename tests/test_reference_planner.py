"""The reference planner reaches the goal, as pyRDDLGym's own environment judges it."""

from __future__ import annotations

import numpy as np
import pyRDDLGym
import pytest

from tamp_mj import PlanningError, load_problem
from tamp_mj import actions as A
from tamp_mj.generator import GeneratorSpec, generate_instance
from tamp_mj.errors import UsageError
from tamp_mj.planners.reference import plan_reference, reference_plan
from tamp_mj.simulator import Simulator


def rewards_in_pyrddlgym(problem, plan) -> list[float]:
    """Runs a plan in a plain pyRDDLGym environment, independent of tamp_mj's simulator."""
    env = pyRDDLGym.make(str(problem.domain_path), str(problem.instance_path))
    env.reset(seed=0)
    rewards = []
    for action in plan:
        _, reward, terminated, truncated, _ = env.step(action)
        rewards.append(reward)
        if terminated or truncated:
            break
    return rewards


@pytest.mark.parametrize("instance, length", [(0, 8), (1, 18), (2, 8), (3, 18)])
def test_the_reference_plan_solves_each_paper_instance(instance, length):
    problem = load_problem(instance)
    plan = reference_plan(problem)
    rewards = rewards_in_pyrddlgym(problem, plan)
    assert len(rewards) == len(plan) == length
    assert rewards[-1] == 1.0 and sum(rewards) == 1.0


def generated_specs():
    rng = np.random.default_rng(2024)
    return [(seed, int(rng.integers(2, 5)), int(rng.integers(2, 7))) for seed in range(50)]


@pytest.mark.parametrize("seed, shelves, cans", generated_specs())
def test_the_reference_plan_solves_generated_instances(tmp_path, seed, shelves, cans):
    path = generate_instance(seed, tmp_path / "g.rddl", GeneratorSpec(n_shelves=shelves, n_cans=cans))
    problem = load_problem(path)
    plan = reference_plan(problem)
    rewards = rewards_in_pyrddlgym(problem, plan)
    assert len(rewards) == len(plan) and rewards[-1] == 1.0


def test_the_reference_plan_starts_from_a_given_state(instance0):
    sim = Simulator(instance0)
    plan = reference_plan(instance0)
    for action in plan[:4]:  # up to and including pick-up(c0)
        sim.step(action)
    rest = reference_plan(instance0, sim.state)
    assert sim.state.held_can == "c0"
    assert [sim.step(a).reward for a in rest][-1] == 1.0


def test_a_stochastic_problem_gets_a_plan_that_solves_its_deterministic_twin(instance0, instance0_stochastic):
    plan = reference_plan(instance0_stochastic)
    assert plan != reference_plan(instance0)  # it stops mid-reach instead of touching the can
    rewards = rewards_in_pyrddlgym(instance0, plan)
    assert rewards[-1] == 1.0 and len(plan) == len(reference_plan(instance0))


def test_an_unsolvable_instance_raises_a_planning_error(tmp_path):
    # Two 1.6 x 1.6 shelves, each filled by one 1.5-wide can: neither takes another.
    text = load_problem(0).instance_path.read_text()
    for old, new in [
        ("MAX_X = 10.0; MIN_Y = 0.0; MAX_Y = 10.0;", "MAX_X = 1.6; MIN_Y = 0.0; MAX_Y = 1.6;"),
        ("SIZE_X_c(c0) = 1.0; SIZE_Y_c(c0) = 1.0;", "SIZE_X_c(c0) = 1.5; SIZE_Y_c(c0) = 1.5;"),
        ("SIZE_X_c(c1) = 1.0; SIZE_Y_c(c1) = 1.0;", "SIZE_X_c(c1) = 1.5; SIZE_Y_c(c1) = 1.5;"),
        ("SIZE_X_c(c2) = 1.0; SIZE_Y_c(c2) = 1.0;", ""),
        ("can : {c0, c1, c2};", "can : {c0, c1};"),
        ("x_position_c(c0) = 2.0; y_position_c(c0) = 2.0;", "x_position_c(c0) = 0.0; y_position_c(c0) = 0.0;"),
        ("x_position_c(c1) = 4.0; y_position_c(c1) = 7.0;", "x_position_c(c1) = 0.0; y_position_c(c1) = 0.0;"),
        ("on-shelf(c2, s2) = true; x_position_c(c2) = 1.0; y_position_c(c2) = 7.0;", ""),
    ]:
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "crowded.rddl"
    path.write_text(text)
    with pytest.raises(PlanningError, match="no free place"):
        reference_plan(load_problem(path))


def test_plans_are_readable(instance0):
    assert [A.describe(a) for a in reference_plan(instance0)[:4]] == [
        "move(2, 0)", "extend-to-shelf", "move(0, 2)", "pick-up(c0)",
    ]


@pytest.mark.parametrize("instance", [0, 1, 3])
def test_replanning_after_every_step_takes_no_more_steps_than_the_plan(instance):
    problem = load_problem(instance)
    sim = Simulator(problem)
    length = len(reference_plan(problem))
    for step in range(length):
        transition = sim.step(reference_plan(problem, sim.state)[0], strict=True)
        if transition.goal_reached:
            break
    assert transition.goal_reached and step + 1 == length


@pytest.mark.parametrize("instance", [0, 3])
def test_replanning_every_step_reaches_the_goal_in_the_stochastic_domain(instance):
    problem = load_problem(instance, "stochastic")
    reached = 0
    for seed in range(5):
        sim = Simulator(problem, seed=seed)
        for _ in range(problem.horizon):
            if sim.step(reference_plan(problem, sim.state)[0]).goal_reached:
                reached += 1
                break
    assert reached == 5


def test_the_reference_planner_refuses_options_it_does_not_have(instance0):
    assert plan_reference(instance0, None, 0, {"replan": 2}).actions == reference_plan(instance0)
    with pytest.raises(UsageError, match="colour"):
        plan_reference(instance0, None, 0, {"colour": "red"})
