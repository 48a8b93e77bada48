"""Environment steps per second: the Gymnasium environment beside the functional JAX one at 1 to 4,096 parallel environments.

    python benchmarks/env_throughput.py [--instance 2] [--domain deterministic] [--runs 5] [--steps 100]

Both take uniformly random actions of the 'discrete' layout (a primitive and real moves). The
Gymnasium environment (tamp_mj/CanStorage-v0, pyRDDLGym's simulator) steps one environment at a
time; the functional one (tamp_mj.envs.functional) steps N environments at once, `--steps` steps
in one jitted lax.scan with the auto-reset. Medians over `--runs` runs, compile time excluded and
printed apart. Prints a Markdown table with each rate's ratio to the Gymnasium environment.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import jax
import numpy as np

import tamp_mj.envs  # noqa: F401  (registers the Gymnasium environments)
from tamp_mj.envs.functional import make

PARALLEL = (1, 64, 1024, 4096)


def gymnasium_rate(instance: str, domain: str, steps: int, runs: int) -> float:
    """Steps per second of the Gymnasium environment with random actions (reset when an episode ends)."""
    env = gym.make("tamp_mj/CanStorage-v0", instance=instance, domain=domain, booleans="discrete")
    env.action_space.seed(0)
    env.reset(seed=0)
    rates = []
    for _ in range(runs):
        started = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                env.reset()
        rates.append(steps / (time.perf_counter() - started))
    return statistics.median(rates)


def functional_rate(instance: str, domain: str, parallel: int, steps: int, runs: int) -> tuple[float, float]:
    """(steps per second, compile seconds) of `parallel` functional environments with random actions."""
    env, params = make(instance=instance, domain=domain, booleans="discrete")
    space = env.action_space(params)

    def one(key, state):
        act_key, step_key = jax.random.split(key)
        _, state, reward, done, _ = env.step(step_key, state, space.sample(act_key), params)
        return state, reward

    def rollout(key, states):
        def body(states, key):
            return jax.vmap(one)(jax.random.split(key, parallel), states)

        return jax.lax.scan(body, states, jax.random.split(key, steps))

    program = jax.jit(rollout)
    _, states = jax.vmap(env.reset, in_axes=(0, None))(jax.random.split(jax.random.PRNGKey(0), parallel), params)
    started = time.perf_counter()
    states, _ = jax.block_until_ready(program(jax.random.PRNGKey(1), states))
    compile_seconds = time.perf_counter() - started
    rates = []
    for run in range(runs):
        started = time.perf_counter()
        states, _ = jax.block_until_ready(program(jax.random.PRNGKey(2 + run), states))
        rates.append(parallel * steps / (time.perf_counter() - started))
    return statistics.median(rates), compile_seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instance", default="2")
    parser.add_argument("--domain", default="deterministic")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--steps", type=int, default=100)
    args = parser.parse_args()
    base = gymnasium_rate(args.instance, args.domain, 10 * args.steps, args.runs)
    print(f"instance {args.instance}, domain {args.domain}, random actions, median of {args.runs} runs\n")
    print("| environment | parallel | steps/s | x Gymnasium | compile s |")
    print("|---|---|---|---|---|")
    print(f"| Gymnasium (tamp_mj/CanStorage-v0) | 1 | {base:,.0f} | 1 | - |")
    for parallel in PARALLEL:
        rate, compile_seconds = functional_rate(args.instance, args.domain, parallel, args.steps, args.runs)
        print(f"| functional (JAX) | {parallel:,} | {rate:,.0f} | {rate / base:,.0f} | {compile_seconds:.1f} |", flush=True)


if __name__ == "__main__":
    np.set_printoptions(precision=3)
    main()
