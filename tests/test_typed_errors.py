"""The Python API's arguments of the wrong type or value get typed errors naming the field, not Python's TypeError or AttributeError."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tamp_mj.envs  # noqa: F401  (registers the environments)
from tamp_mj import InstanceError, Simulator, StateError, load_problem
from tamp_mj.errors import UsageError

IDS = ("tamp_mj/CanStorage-v0", "tamp_mj/CanStoragePhysics-v0")


@pytest.mark.parametrize("instance", [-1, np.int64(-2), 99])
def test_an_instance_number_outside_the_papers_is_an_instance_error(instance):
    with pytest.raises(InstanceError, match="instance: unknown instance number"):
        load_problem(instance)
    with pytest.raises(InstanceError, match="instance: unknown instance number"):
        gym.make(IDS[0], instance=instance)


@pytest.mark.parametrize(("field", "value"), [("instance", None), ("instance", 1.5), ("instance", True), ("instance", [0]),
                                              ("domain", 3), ("domain", None)])
def test_an_instance_or_domain_of_another_type_is_a_usage_error_naming_it(field, value):
    with pytest.raises(UsageError, match=f"^{field}: must be"):
        load_problem(**{"instance": 0, field: value})


def test_an_instance_number_of_numpys_integer_type_loads():
    assert load_problem(np.int64(1)).name == load_problem(1).name


@pytest.mark.parametrize("env_id", IDS)
def test_an_unknown_environment_option_is_a_usage_error_that_suggests_the_option(env_id):
    with pytest.raises(UsageError, match="^instnce: not an option of this environment; did you mean instance"):
        gym.make(env_id, instnce=1)
    with pytest.raises(UsageError, match="^colour: not an option .*the options are instance, domain"):
        gym.make(env_id, colour="red")


@pytest.mark.parametrize("scale", ["x", None, True, -1.0, float("nan")])
def test_a_shaping_scale_that_is_no_finite_non_negative_number_is_a_usage_error(scale):
    with pytest.raises(UsageError, match="^shaped_reward: must be a finite scale"):
        gym.make(IDS[0], shaped_reward=scale)


@pytest.mark.parametrize("state", [{}, None, "state", 0])
def test_setting_a_simulator_to_something_that_is_no_symbolic_state_is_a_state_error_and_changes_nothing(state):
    simulator = Simulator(load_problem(0))
    before = simulator.state
    with pytest.raises(StateError, match="^state: must be a SymbolicState"):
        simulator.set_state(state)
    assert simulator.state == before
