"""Random action sequences, several boolean actions at once included, never break an invariant."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from invariants import broken_invariants
from tamp_mj import Simulator, load_problem
from tamp_mj.planners.reference import reference_plan


def random_action(problem, rng: np.random.Generator) -> dict:
    """Any mix of actions: often one boolean, sometimes several, sometimes only moves."""
    action: dict = {}
    booleans = ["extend-to-shelf", "retract-off-shelf"]
    booleans += [f"pick-up___{c}" for c in problem.cans] + [f"put-down___{c}" for c in problem.cans]
    booleans += [f"change-shelf___{a}__{b}" for a in problem.shelves for b in problem.shelves]
    count = rng.choice([0, 1, 1, 1, 2, 3])
    for name in rng.choice(booleans, size=count, replace=False):
        action[str(name)] = True
    if rng.random() < 0.7:
        action["move_x"] = float(rng.normal(0.0, 3.0))
    if rng.random() < 0.7:
        action["move_y"] = float(rng.normal(0.0, 3.0))
    return action


def run_random_walk(problem, seed: int, steps: int) -> None:
    """Follows part of the reference plan (to reach states with a held can), then acts at random."""
    rng = np.random.default_rng(seed)
    sim = Simulator(problem, seed=seed)
    plan = reference_plan(problem)
    prefix = plan[: rng.integers(0, len(plan))]
    for i in range(steps):
        action = prefix[i] if i < len(prefix) else random_action(problem, rng)
        transition = sim.step(action)
        broken = broken_invariants(transition.fluents, problem)
        assert not broken, f"seed {seed}, step {i}, action {action}: {broken}"
        if transition.goal_reached:
            sim.reset()


@pytest.mark.parametrize("instance", [0, 1, 3])
@pytest.mark.parametrize("domain", ["deterministic", "stochastic"])
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1))
def test_random_actions_never_break_an_invariant(instance, domain, seed):
    run_random_walk(load_problem(instance, domain), seed, steps=40)


def test_the_invariant_checker_catches_two_working_shelves(instance0):
    sim = Simulator(instance0)
    fluents = {k: np.copy(v) for k, v in sim.env.sampler.subs.items()}
    fluents["working-shelf"][:] = True
    assert "2 working shelves" in broken_invariants(fluents, instance0)
