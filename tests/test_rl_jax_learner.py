"""What PPO-jax learns from: the action mask agrees with pyRDDLGym's preconditions, evaluation feeds the network what
training did, and the progress potential rises at every delivery stage of the reference plans."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tamp_mj.actions import describe
from tamp_mj.envs.functional import make
from tamp_mj.errors import PreconditionError
from tamp_mj.planners.reference import reference_plan
from tamp_mj.planners.tamp.compiled import float64
from tamp_mj.problem import load_problem
from tamp_mj.rl.jax.network import ActorCritic
from tamp_mj.rl.jax.policy import JaxPolicy
from tamp_mj.rl.jax.progress import learner_potential
from tamp_mj.rl.jax.task import LearningTask
from tamp_mj.rl.train import make_env
from tamp_mj.simulator import Simulator
from tamp_mj.symbolic_state import SymbolicState


@pytest.fixture(autouse=True)
def x64():
    with float64():
        yield


def task_of(instance, domain="deterministic"):
    env, params = make(instance=instance, domain=domain, booleans="discrete")
    return LearningTask(env, jax.tree_util.tree_map(lambda x: x[None], params), 1.0, 100)


def walk(task, plan, extra_random: int, seed: int = 0):
    """The functional states' fluents along `plan` (but its last step), then along `extra_random` random primitives."""
    rng = np.random.default_rng(seed)
    env, params = task.env, task.params(0)
    step = jax.jit(lambda key, state, action: env.step_env(key, state, action, params))
    _, state = env.reset(jax.random.PRNGKey(0), params)
    actions = [env.actions.encode(a) for a in plan[:-1]]
    actions += [task.table.action(jnp.asarray(code)) for code in rng.integers(0, task.table.n, extra_random)]
    states = [state.fluents]
    for k, action in enumerate(actions):
        _, state, _, done, _ = step(jax.random.PRNGKey(k), state, action)
        if bool(done):
            break
        states.append(state.fluents)
    return states


def symbolic_of(state, problem):
    """The SymbolicState of a functional state's fluents."""
    fluents = {name: np.asarray(value) for name, value in state.items()}
    return SymbolicState.from_fluents(fluents, problem.shelves, problem.cans)


def test_the_mask_allows_exactly_the_primitives_whose_preconditions_pyrddlgym_finds_true():
    problem = load_problem(1)
    task = task_of(1)
    plan = reference_plan(problem)
    states = walk(task, plan, extra_random=12)
    simulator = Simulator(problem)
    mask_of = jax.jit(lambda fluents: task.observation.mask(fluents, task.params(0).non_fluents))
    checked = 0
    for state in states:
        symbolic = symbolic_of(state, problem)
        mask = np.asarray(mask_of(state))
        for primitive, allowed in zip(task.table.primitives, mask):
            simulator.set_state(symbolic)
            try:
                simulator.step(primitive, strict=True)
                applied = True
            except PreconditionError:
                applied = False
            assert applied == bool(allowed), (describe(primitive), symbolic)
            checked += 1
    assert checked >= 20 * task.table.n
    start = np.asarray(mask_of(states[0]))
    assert [describe(p) for p, m in zip(task.table.primitives, start) if m] == [
        "extend-to-shelf", "change-shelf(s1, s2)", "move(1, 0)", "move(2, 0)", "move(4, 0)"]


def test_in_the_stochastic_domain_the_mask_is_the_intended_step_s_so_a_pick_up_at_one_unit_stays_available():
    deterministic, stochastic = task_of(2), task_of(2, "stochastic")
    plan = reference_plan(load_problem(2))
    states = walk(deterministic, plan, extra_random=30, seed=1)
    nf_d, nf_s = deterministic.params(0).non_fluents, stochastic.params(0).non_fluents
    mask_d = jax.jit(lambda f: deterministic.observation.mask(f, nf_d))
    mask_s = jax.jit(lambda f: stochastic.observation.mask(f, nf_s))
    for state in states:
        assert np.array_equal(np.asarray(mask_d(state)), np.asarray(mask_s(state)))
    # The reference plan picks c0 up touching it; one unit back (pick-up probability 1/2) the pick-up stays available.
    fluents = dict(next(s for s, a in zip(states, plan) if describe(a) == "pick-up(c0)"))
    fluents["y_position_a"] = fluents["y_position_c"][0] - 1.0
    pick = stochastic.table.primitives.index({"pick-up___c0": True})
    assert bool(mask_s(fluents)[pick]) and bool(mask_d(fluents)[pick])
    fluents["y_position_a"] = fluents["y_position_c"][0] - 1.5
    assert not bool(mask_s(fluents)[pick])


def test_evaluation_builds_from_the_gymnasium_observation_the_network_input_that_training_built():
    task = task_of(0)
    seen = task.observation
    network = ActorCritic(task.table.n, seen.low, seen.high, masked=True)
    params = network.init(jax.random.PRNGKey(3), jnp.zeros((1, seen.size), jnp.float32))
    policy = JaxPolicy(network, params, load_problem(0))
    env = make_env("0", "deterministic")
    observation, _ = env.reset(seed=4)
    _, state = task.reset(jax.random.PRNGKey(0))
    step, observe = jax.jit(task.step), jax.jit(task.observe)
    rng = np.random.default_rng(5)
    for k in range(25):
        expected = observe(state)
        np.testing.assert_array_equal(np.asarray(policy._input(jnp.asarray(observation))), np.asarray(expected))
        choice, _ = policy.predict(observation)
        assert bool(expected[-task.table.n + choice])  # the greedy choice is never a masked primitive
        code = int(rng.integers(0, task.table.n))
        observation, _, terminated, truncated, _ = env.step(code)
        _, state, _, done, _ = step(jax.random.PRNGKey(k), state, jnp.asarray(code))
        assert not (terminated or truncated or bool(done))


@pytest.mark.parametrize("instance", [0, 1, 2, 3])
def test_the_progress_potential_rises_at_every_pick_up_change_of_shelf_and_put_down_of_the_reference_plan(instance):
    problem = load_problem(instance)
    task = task_of(instance)
    plan = reference_plan(problem)
    states = walk(task, plan, extra_random=0)
    nf = task.params(0).non_fluents
    values = [float(learner_potential(s, nf)) for s in states]
    for before, after, action in zip(values, values[1:], plan):
        if any(describe(action).startswith(kind) for kind in ("pick-up", "put-down", "change-shelf")):
            assert after > before, (describe(action), before, after)
    assert values[-1] >= len(problem.cans) - 1 + 0.8  # the last can carried onto the shelf, one step from the goal
