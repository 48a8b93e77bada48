"""Speed of the RDDL layer: loading an instance, stepping the exact simulator, and reference planning.

    python benchmarks/rddl_layer.py [--runs 5]

Prints a Markdown table of medians over several runs per paper instance: the time to load and
validate the instance, pyRDDLGym steps per second through tamp_mj's Simulator (strict and not)
beside pyRDDLGym's bare environment, and the reference planner's time and plan length.
"""

from __future__ import annotations

import argparse
import statistics
import time

import pyRDDLGym

from tamp_mj import Simulator, load_problem
from tamp_mj.planners.reference import reference_plan


def seconds(function, runs: int) -> float:
    """The median wall time of `function()` over `runs` calls."""
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def steps_per_second(problem, plan, runs: int, step) -> float:
    """Plan steps per second of `step(action)`, replaying the plan from the initial state."""
    return len(plan) / seconds(lambda: [step(action) for action in plan], runs)


def row(instance: int, runs: int) -> str:
    problem = load_problem(instance)
    plan = reference_plan(problem)
    load = seconds(lambda: load_problem(instance), runs)
    sim = Simulator(problem)
    env = pyRDDLGym.make(str(problem.domain_path), str(problem.instance_path))

    def bare(action):
        if env.done:
            env.reset(seed=0)
        env.step(action)

    def tamp(action, strict):
        if sim.steps % len(plan) == 0:
            sim.reset(0)
        sim.step(action, strict=strict)

    env.reset(seed=0)
    raw = steps_per_second(problem, plan, runs, bare)
    loose = steps_per_second(problem, plan, runs, lambda a: tamp(a, False))
    strict = steps_per_second(problem, plan, runs, lambda a: tamp(a, True))
    planning = seconds(lambda: reference_plan(problem), runs)
    return (
        f"| {instance} | {load * 1000:.0f} | {raw:.0f} | {loose:.0f} | {strict:.0f} | "
        f"{planning * 1000:.0f} | {len(plan)} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5, help="runs per measurement, at least 1 (a median needs one)")
    args = parser.parse_args()
    if args.runs < 1:
        parser.error(f"--runs: must be at least 1, got {args.runs}")
    print("| instance | load ms | bare pyRDDLGym steps/s | Simulator steps/s | strict steps/s | reference plan ms | plan steps |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for instance in range(4):
        print(row(instance, args.runs), flush=True)


if __name__ == "__main__":
    main()
