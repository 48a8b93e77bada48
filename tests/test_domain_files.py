"""The RDDL files themselves: they parse, the two domains agree, and the test domain behaves as the paper says."""

from __future__ import annotations

import difflib

import pyRDDLGym
import pytest

from tamp_mj import load_problem
from tamp_mj.rddl_files import DOMAINS, INSTANCE_NUMBERS, TEST_DOMAIN, TEST_INSTANCE
from tamp_mj.symbolic_state import SymbolicState


@pytest.mark.parametrize("domain", sorted(DOMAINS))
@pytest.mark.parametrize("instance", INSTANCE_NUMBERS)
def test_every_domain_and_instance_parses_and_simulates(domain, instance):
    env = pyRDDLGym.make(str(DOMAINS[domain]), str(load_problem(instance).instance_path))
    env.reset(seed=0)
    for _ in range(5):
        env.step({"extend-to-shelf": True})
    assert env.horizon == 200 and env.discount == 0.99


def test_the_stochastic_domain_differs_only_in_its_noisy_rules():
    deterministic = DOMAINS["deterministic"].read_text().splitlines()
    stochastic = DOMAINS["stochastic"].read_text().splitlines()
    changed = [
        line[1:].strip()
        for line in difflib.unified_diff(deterministic, stochastic, lineterm="", n=0)
        if line[:1] in "+-" and not line.startswith(("+++", "---"))
    ]
    code = [line for line in changed if line and not line.startswith("//")]
    allowed = ("MOVE_VARIANCE", "PICK_UP_DECAY", "pick-up-probability", "pick-up-success(?c) =", "dx =", "dy =", "1.0 - PICK_UP_DECAY")
    assert code and all(any(word in line for word in allowed) for line in code), code


def test_states_round_trip_through_fluent_arrays(instance0):
    fluents = instance0.initial.to_fluents(instance0.shelves, instance0.cans)
    assert SymbolicState.from_fluents(fluents, instance0.shelves, instance0.cans) == instance0.initial


def test_the_test_domain_ignores_moves_that_leave_the_square_and_rewards_the_corner():
    env = pyRDDLGym.make(str(TEST_DOMAIN), str(TEST_INSTANCE))
    env.reset(seed=0)
    state, reward, *_ = env.step({"x_motion": 11.0, "y_motion": 6.0})
    assert (state["x_position_a"], state["y_position_a"], reward) == (0.0, 6.0, 0.0)
    state, reward, *_ = env.step({"x_motion": 10.0, "y_motion": -7.0})
    assert (state["x_position_a"], state["y_position_a"], reward) == (10.0, 6.0, 0.0)
    state, reward, *_ = env.step({"x_motion": 0.0, "y_motion": 4.0})
    assert (state["x_position_a"], state["y_position_a"], reward) == (10.0, 10.0, 1.0)
