"""The functional JAX environment against pyRDDLGym: the same fluents on random walks, the same noise, the same spaces."""

from __future__ import annotations

import dataclasses
import os

import gymnasium as gym
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy import stats

import tamp_mj.envs  # noqa: F401  (registers the Gymnasium environments)
from tamp_mj.envs.functional import make
from tamp_mj.envs.functional.env import EnvState
from tamp_mj.generator import GeneratorSpec, generate_instance
from tamp_mj.planners.reference import reference_plan
from tamp_mj.planners.tamp.compiled import float64
from tamp_mj.problem import load_problem
from tamp_mj.simulator import Simulator

FULL = os.environ.get("TAMP_MJ_FULL") == "1"
"""TAMP_MJ_FULL=1: the full validation (100 walks in each of 10 cases, 1,000 in all; 2,000 draws per noisy outcome)."""
WALKS = 100 if FULL else 12
WALK_STEPS = 40
SAMPLES = 2000 if FULL else 200
# Each case compiles the model's step (about 8 s of XLA on a loaded 2-core machine): CI runs a few.
CASES = [(i, d) for d in ("deterministic", "concurrent") for i in range(4)] if FULL else \
    [(0, "deterministic"), (1, "deterministic"), (2, "deterministic"), (3, "deterministic"), (1, "concurrent"), (3, "concurrent")]


@pytest.fixture(scope="module", autouse=True)
def x64():
    with float64():
        yield


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("generated")
    return [
        generate_instance(3, folder / "two_by_three.rddl", GeneratorSpec()),
        generate_instance(5, folder / "three_by_four.rddl", GeneratorSpec(n_shelves=3, n_cans=4, clearance=0.0, touching=0.5)),
    ]


def random_action(layout, plan_step, rng: np.random.Generator, bound: float) -> dict:
    """A plan's step (half the time) or a random action: moves (often blocked), one boolean, several, or both."""
    if plan_step is not None and rng.random() < 0.5:
        return dict(plan_step)
    action: dict = {}
    kind = rng.integers(4)
    if kind in (0, 3):
        for name in layout.moves:
            if rng.random() < 0.7:
                action[name] = float(rng.choice([rng.integers(-4, 5) / 2, rng.uniform(-bound, bound)]))
    if kind in (1, 3):
        action[layout.booleans[rng.integers(len(layout.booleans))]] = True
    if kind == 2:
        for name in rng.choice(layout.booleans, size=rng.integers(2, 4), replace=False):
            action[str(name)] = True
    return action


def walks(problem, layout, count: int, rng: np.random.Generator) -> list[list[dict]]:
    """`count` walks of WALK_STEPS actions that follow the reference plan half the time."""
    plan = reference_plan(problem)
    bound = float(layout.space["moves"].high[0])
    out = []
    for _ in range(count):
        walk, cursor = [], 0
        for _ in range(WALK_STEPS):
            step = plan[cursor] if cursor < len(plan) else None
            action = random_action(layout, step, rng, bound)
            cursor += action == step
            walk.append(action)
        out.append(walk)
    return out


def run_functional(env, params, encoded: list[list[dict]]):
    """Every walk at once: vmapped over walks, scanned over steps (without the auto-reset)."""
    batch = jax.tree_util.tree_map(lambda *x: np.stack(x), *[jax.tree_util.tree_map(lambda *y: np.stack(y), *w) for w in encoded])

    def one(actions):
        _, state = env.reset(jax.random.PRNGKey(0), params)

        def body(state, action):
            obs, state, reward, done, info = env.step_env(jax.random.PRNGKey(0), state, action, params)
            return state, (state.fluents, obs, reward, info["terminated"])

        return jax.lax.scan(body, state, actions)[1]

    return jax.tree_util.tree_map(np.asarray, jax.jit(jax.vmap(one))(batch))


def compare_walks(problem, domain_walks, booleans="multibinary"):
    env, params = make(problem=problem, booleans=booleans)
    encoded = [[env.actions.encode(a) for a in walk] for walk in domain_walks]
    fluents, _, rewards, terminated = run_functional(env, params, encoded)
    simulator = Simulator(problem)
    compared = 0
    for w, walk in enumerate(domain_walks):
        simulator.reset(0)
        for t, action in enumerate(walk):
            transition = simulator.step(env.actions.decode(encoded[w][t]))
            for name in env.model.state_names:
                np.testing.assert_allclose(fluents[name][w, t], transition.fluents[name], atol=1e-9, rtol=0,
                                           err_msg=f"walk {w} step {t}: {name}")
            assert rewards[w, t] == transition.reward, f"walk {w} step {t}: reward"
            assert bool(terminated[w, t]) == transition.goal_reached, f"walk {w} step {t}: termination"
            compared += 1
            if transition.goal_reached:
                break
    return compared


@pytest.mark.parametrize("instance, domain", CASES)
def test_every_fluent_equals_pyrddlgyms_on_random_walks_of_the_papers_instances(instance, domain):
    problem = load_problem(instance, domain)
    layout = tamp_mj.envs.spaces.action_layout(problem)
    assert compare_walks(problem, walks(problem, layout, WALKS, np.random.default_rng(instance))) >= WALKS


@pytest.mark.parametrize("domain", ["deterministic", "concurrent"])
def test_every_fluent_equals_pyrddlgyms_on_random_walks_of_generated_instances(generated, domain):
    for seed, path in enumerate(generated if FULL else generated[1:]):
        problem = load_problem(path, domain)
        layout = tamp_mj.envs.spaces.action_layout(problem)
        compare_walks(problem, walks(problem, layout, WALKS, np.random.default_rng(10 + seed)))


def test_the_walks_include_several_booleans_at_once_blocked_moves_and_goals():
    problem = load_problem(1)
    layout = tamp_mj.envs.spaces.action_layout(problem)
    chosen = walks(problem, layout, 20, np.random.default_rng(1))
    simulator = Simulator(problem)
    several = blocked = goals = 0
    for walk in chosen:
        simulator.reset(0)
        for action in walk:
            several += sum(1 for k, v in action.items() if v is True) > 1
            transition = simulator.step(action)
            blocked += any(float(action.get(m, 0.0)) != 0.0 for m in layout.moves) and transition.applied is not True
            goals += transition.goal_reached
            if transition.goal_reached:
                break
    assert several > 20 and blocked > 20 and goals >= 1


@pytest.mark.parametrize("booleans", ["multibinary", "discrete"])
def test_observation_reward_and_termination_equal_the_gymnasium_environments_with_the_shaped_reward(booleans):
    gym_env = gym.make("tamp_mj/CanStorage-v0", instance=1, booleans=booleans, shaped_reward=1.0).unwrapped
    env, params = make(instance=1, booleans=booleans, shaped_reward=1.0)
    rng = np.random.default_rng(4)
    randoms = [gym_env.actions.space.sample() for _ in range(8)] if booleans == "multibinary" else \
        [{"moves": rng.uniform(-3, 3, 2).astype(np.float32), "primitive": int(rng.integers(17))} for _ in range(8)]
    plan = [gym_env.actions.encode(a) for a in reference_plan(gym_env.problem)]
    step = jax.jit(env.step_env)
    for actions in (randoms, plan):
        obs, _ = gym_env.reset(seed=0)
        jobs, state = env.reset(jax.random.PRNGKey(0), params)
        np.testing.assert_array_equal(np.asarray(jobs), obs)
        for action in actions:
            obs, reward, terminated, truncated, _ = gym_env.step(action)
            jobs, state, jreward, jdone, info = step(jax.random.PRNGKey(0), state, action, params)
            np.testing.assert_array_equal(np.asarray(jobs), obs)
            assert np.isclose(float(jreward), reward, rtol=0, atol=1e-9)
            assert bool(info["terminated"]) == terminated and bool(info["truncated"]) == truncated
    assert terminated


def test_the_spaces_are_the_gymnasium_environments_and_their_samples_lie_in_them():
    gym_env = gym.make("tamp_mj/CanStorage-v0", instance=3).unwrapped
    env, params = make(instance=3)
    box = env.observation_space(params)
    np.testing.assert_array_equal(box.low, gym_env.observation_space.low)
    np.testing.assert_array_equal(box.high, gym_env.observation_space.high)
    space = env.action_space(params)
    assert space.spaces["booleans"].n == gym_env.action_space["booleans"].n == 19
    sample = space.sample(jax.random.PRNGKey(1))
    assert bool(space.contains(sample)) and gym_env.action_space.contains(jax.tree_util.tree_map(np.asarray, sample))
    obs, _ = env.reset(jax.random.PRNGKey(0), params)
    assert bool(box.contains(obs)) and obs.dtype == jnp.float32


def test_an_episode_resets_itself_at_the_goal_and_at_the_horizon_as_gymnax_environments_do():
    env, params = make(instance=2)
    first, state = env.reset(jax.random.PRNGKey(0), params)
    step = jax.jit(env.step)
    for action in reference_plan(env.problem):
        obs, state, reward, done, info = step(jax.random.PRNGKey(0), state, env.actions.encode(action), params)
    assert bool(done) and bool(info["terminated"]) and float(reward) == 1.0
    np.testing.assert_array_equal(np.asarray(obs), np.asarray(first))
    assert int(state.time) == 0
    short = params._replace(horizon=jnp.asarray(3, jnp.int32))
    idle = {"moves": np.zeros(2, np.float32), "booleans": np.zeros(10, np.int8)}
    dones = []
    for _ in range(3):
        _, state, _, done, info = step(jax.random.PRNGKey(0), state, idle, short)
        dones.append((bool(done), bool(info["truncated"])))
    assert dones == [(False, False), (False, False), (True, True)]


def test_thousands_of_environments_step_at_once_under_jit_and_vmap():
    env, params = make(instance=3, booleans="discrete")
    n = 2048
    keys = jax.random.split(jax.random.PRNGKey(0), n)
    obs, states = jax.vmap(env.reset, in_axes=(0, None))(keys, params)
    actions = jax.vmap(env.action_space(params).sample)(keys)
    obs, states, rewards, dones, _ = jax.jit(jax.vmap(env.step, in_axes=(0, 0, 0, None)))(keys, states, actions, params)
    assert obs.shape == (n, 29) and rewards.shape == (n,)
    assert len(np.unique(np.asarray(obs), axis=0)) > 10


# ---- the stochastic twins: the same noise as pyRDDLGym's sampler --------------------------------------------------


def pyrddlgym_outcomes(problem, cases, count: int) -> dict[str, np.ndarray]:
    """`count` draws of every state fluent after each (state, action) case, from pyRDDLGym's sampler: (cases, count, ...)."""
    simulator = Simulator(problem, seed=0)
    draws = []
    for state, action in cases:
        for _ in range(count):
            simulator.set_state(state)
            draws.append(simulator.step(action).fluents)
    return {name: np.array([d[name] for d in draws], dtype=float).reshape(len(cases), count, *np.shape(draws[0][name]))
            for name in problem.model.state_fluents}


def functional_outcomes(problem, cases, count: int) -> dict[str, np.ndarray]:
    """The same from the functional environment, every case and draw in one vmapped call."""
    env, params = make(problem=problem)

    def start(state):
        fluents = state.to_fluents(problem.shelves, problem.cans)
        return EnvState({k: jnp.asarray(fluents[k], v.dtype) for k, v in env.model.initial.items()}, jnp.zeros((), jnp.int32))

    states = jax.tree_util.tree_map(lambda *x: jnp.stack(x), *[start(state) for state, _ in cases])
    actions = jax.tree_util.tree_map(lambda *x: np.stack(x), *[env.actions.encode(action) for _, action in cases])
    keys = jax.random.split(jax.random.PRNGKey(7), (len(cases), count))
    draws = jax.vmap(env.step_env, in_axes=(0, None, None, None))
    _, after, *_ = jax.jit(jax.vmap(draws, in_axes=(0, 0, 0, None)))(keys, states, actions, params)
    return {name: np.asarray(value, dtype=float) for name, value in after.fluents.items()}


DISTANCES = (0.3, 0.6, 0.9)


@pytest.mark.parametrize("domain", ["stochastic", "concurrent-stochastic"] if FULL else ["stochastic"])
def test_pick_up_succeeds_as_often_as_in_pyrddlgym_at_each_distance(domain):
    problem = load_problem(2, domain)
    cases = [(dataclasses.replace(problem.initial, arm_x=2.0, arm_y=2.0 - d), {"pick-up___c0": True}) for d in DISTANCES]
    ours = functional_outcomes(problem, cases, SAMPLES)["holding"][..., 0]
    theirs = pyrddlgym_outcomes(problem, cases, SAMPLES)["holding"][..., 0]
    for i, distance in enumerate(DISTANCES):
        a, b = ours[i].sum(), theirs[i].sum()
        assert stats.fisher_exact([[a, SAMPLES - a], [b, SAMPLES - b]]).pvalue > 0.001, distance
        expected = 1 - 0.5 * distance
        assert abs(ours[i].mean() - expected) < 4 * np.sqrt(expected * (1 - expected) / SAMPLES), distance


MOVES = ({"move_x": 3.0}, {"move_x": -1.0}, {"move_y": 1.0})


@pytest.mark.parametrize("domain", ["stochastic", "concurrent-stochastic"] if FULL else ["concurrent-stochastic"])
def test_a_noisy_move_lands_as_pyrddlgyms_does_by_a_two_sample_test(domain):
    problem = load_problem(2, domain)
    state = dataclasses.replace(problem.initial, arm_x=0.0, arm_y=0.0)
    cases = [(state, move) for move in MOVES]
    ours_all, theirs_all = functional_outcomes(problem, cases, SAMPLES), pyrddlgym_outcomes(problem, cases, SAMPLES)
    for i, move in enumerate(MOVES):
        fluent = "x_position_a" if "move_x" in move else "y_position_a"
        ours, theirs = ours_all[fluent][i], theirs_all[fluent][i]
        assert stats.ks_2samp(ours, theirs).pvalue > 0.001, MOVES[i]
        assert stats.mannwhitneyu(ours, theirs).pvalue > 0.001, MOVES[i]
        if i == 0:
            # The noise is real: a move of 3 lands with a spread of about 1 (none leaves the 10-unit shelf).
            assert 0.7 < np.std(ours) < 1.3
