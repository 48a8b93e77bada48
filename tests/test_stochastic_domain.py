"""The stochastic domain's noise matches its specification within sampling error."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from tamp_mj import Simulator, load_problem
from tamp_mj import actions as A
from tamp_mj.rddl_files import RDDL_DIR

# Bounds are in standard errors: a correct domain fails one of these checks
# with probability well under 1e-4.
Z = 4.5


@pytest.mark.parametrize("distance", [0.0, 0.4, 1.0])
def test_pick_up_succeeds_with_the_specified_probability(instance0_stochastic, distance):
    problem = instance0_stochastic
    sim = Simulator(problem, seed=int(distance * 10))
    start = replace(problem.initial, arm_x=2.0, arm_y=2.0 - distance)  # c0 is at (2, 2)
    trials = 600
    successes = 0
    for _ in range(trials):
        sim.set_state(start)
        successes += sim.step(A.pick_up("c0")).state.held_can == "c0"
    p = min(1.0, max(0.0, 1.0 - 0.5 * distance))  # PICK_UP_DECAY = 0.5
    stderr = max(np.sqrt(p * (1 - p) / trials), 1e-12)
    assert abs(successes / trials - p) <= Z * stderr + 1e-12


def test_a_failed_pick_up_changes_nothing(instance0_stochastic):
    problem = instance0_stochastic
    sim = Simulator(problem, seed=3)
    start = replace(problem.initial, arm_x=2.0, arm_y=1.0)
    outcomes = set()
    for _ in range(50):
        sim.set_state(start)
        transition = sim.step(A.pick_up("c0"))
        outcomes.add(transition.state.held_can)
        if transition.state.held_can is None:
            assert transition.state == start
    assert outcomes == {None, "c0"}


@pytest.mark.parametrize("axis", ["x", "y"])
def test_moves_land_at_normal_samples_with_variance_one(instance0_stochastic, axis):
    problem = instance0_stochastic
    sim = Simulator(problem, seed=11)
    # The arm in the middle of s2's free left half, far from cans and edges.
    start = replace(problem.initial, arm_x=4.5, arm_y=3.0, working_shelf="s2") if axis == "y" else \
        replace(problem.initial, arm_x=4.5)
    samples = []
    for _ in range(1500):
        sim.set_state(start)
        state = sim.step(A.move(dx=0.5) if axis == "x" else A.move(dy=0.5)).state
        samples.append((state.arm_x - start.arm_x) if axis == "x" else (state.arm_y - start.arm_y))
    samples = np.array(samples)
    moved = samples[samples != 0.0]  # blocked samples (rare: off the shelf or into a can) stay put
    assert len(moved) > 0.97 * len(samples)
    n = len(moved)
    assert abs(moved.mean() - 0.5) <= Z * np.sqrt(1.0 / n)
    assert abs(moved.var(ddof=1) - 1.0) <= Z * np.sqrt(2.0 / (n - 1))


def test_a_zero_move_stays_put(instance0_stochastic):
    sim = Simulator(instance0_stochastic, seed=1)
    sim.step(A.extend())
    state = sim.step({}).state
    assert (state.arm_x, state.arm_y) == (0.0, 0.0)


def test_the_same_seed_gives_the_same_trajectory(instance0_stochastic):
    def trajectory(seed):
        sim = Simulator(instance0_stochastic, seed=seed)
        sim.step(A.extend())
        return [sim.step(A.move(dx=1.0, dy=1.0)).state for _ in range(5)]

    assert trajectory(5) == trajectory(5)
    assert trajectory(5) != trajectory(6)


STOCHASTIC_FILES = sorted(RDDL_DIR.glob("*stochastic*.rddl")) + sorted((Path(__file__).parent / "data").glob("*stochastic*.rddl"))
SHORT_CIRCUITING = {("boolean", "^"), ("boolean", "|"), ("boolean", "=>"), ("aggregation", "exists"), ("aggregation", "forall")}


def draws_inside_short_circuits(expression, inside=None):
    """(operator, draw) for each random draw that stands somewhere inside a conjunction, disjunction, implication or quantifier."""
    etype = getattr(expression, "etype", None)
    if etype is None:
        return
    if etype[0] == "randomvar" and inside is not None:
        yield inside, etype[1]
    if etype in SHORT_CIRCUITING:
        inside = inside or etype[1]
    for argument in expression.args if isinstance(expression.args, (list, tuple)) else []:
        yield from draws_inside_short_circuits(argument[1] if isinstance(argument, tuple) else argument, inside)


@pytest.mark.parametrize("path", STOCHASTIC_FILES, ids=lambda p: p.name)
def test_no_random_draw_stands_inside_a_conjunction_disjunction_or_quantifier(path):
    # rddlsim evaluates every term of a conjunction twice (once for an early exit), so a draw there is sampled twice.
    model = load_problem(0, path).model
    expressions = {name: expression for name, (_, expression) in model.cpfs.items()} | {"reward": model.reward}
    found = {name: list(draws_inside_short_circuits(expression)) for name, expression in expressions.items()}
    assert {name: hits for name, hits in found.items() if hits} == {}
    assert any(name == "pick-up-success" for name in found), "the pick-up's draw is where this test looks"


def test_the_check_finds_a_draw_inside_a_conjunction(tmp_path):
    path = tmp_path / "domain.rddl"
    path.write_text(STOCHASTIC_FILES[0].read_text().replace(
        "if (pick-up-conditions(?c)) then Bernoulli(pick-up-probability(?c)) else false",
        "pick-up-conditions(?c) ^ Bernoulli(pick-up-probability(?c))",
    ))
    model = load_problem(0, path).model
    assert list(draws_inside_short_circuits(model.cpfs["pick-up-success"][1])) == [("^", "Bernoulli")]
