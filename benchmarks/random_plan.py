"""The random-plan baseline: open-loop random plans run in pyRDDLGym, the yardstick a planner's claim must beat.

    python benchmarks/random_plan.py [--instances 0,1,2,3] [--domains deterministic,concurrent] [--seeds 30]

A concurrent domain gets random concurrent steps: each boolean action on with probability 1/2 and
each move drawn from N(0, 1). A sequential one gets one random primitive a step: one of its
grounded boolean actions or a move (N(0, 1) per axis), uniformly. A plan is 200 steps, run open
loop from the instance's initial state; it succeeds if a step earns the goal reward.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tamp_mj import Simulator, load_problem  # noqa: E402
from tamp_mj.planners.tamp.task import Task  # noqa: E402

STEPS = 200


def random_plan(task: Task, concurrent: bool, rng: np.random.Generator, steps: int = STEPS) -> list[dict]:
    """A random plan of `steps` grounded actions for `task`."""
    moves = [name for name in task.model.ground_vars_with_values(task.noop()) if
             task.model.parse_grounded(name)[0] in task.real_actions]
    booleans = [b.grounded for b in task.booleans]
    plan = []
    for _ in range(steps):
        if concurrent:
            action = {name: True for name in booleans if rng.random() < 0.5}
            action.update({name: float(rng.normal()) for name in moves})
        else:
            choice = int(rng.integers(len(booleans) + 1))
            action = {booleans[choice]: True} if choice < len(booleans) else {m: float(rng.normal()) for m in moves}
        plan.append(action)
    return plan


def reaches_goal(problem, plan: list[dict], seed: int) -> bool:
    """Whether the plan, run open loop in pyRDDLGym from the initial state, earns the goal reward."""
    simulator = Simulator(problem, seed=seed)
    for action in plan:
        if simulator.step(action).reward > 0:
            return True
    return False


def solved(instance: str, domain: str, seeds: int) -> int:
    """How many of `seeds` random plans reach the goal on one instance."""
    problem = load_problem(int(instance) if instance.isdigit() else instance, domain)
    task = Task.from_model(problem.model, problem.domain_path, problem.instance_path)
    concurrent = "concurrent" in str(problem.domain_path)
    return sum(reaches_goal(problem, random_plan(task, concurrent, np.random.default_rng(seed)), seed)
               for seed in range(seeds))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", default="0,1,2,3")
    parser.add_argument("--domains", default="deterministic,concurrent")
    parser.add_argument("--seeds", type=int, default=30)
    args = parser.parse_args()
    print(f"| instance | domain | random plans reaching the goal (of {args.seeds}, {STEPS} steps, open loop) |")
    print("|---|---|---|")
    for domain in args.domains.split(","):
        for instance in args.instances.split(","):
            print(f"| {instance} | {domain} | {solved(instance, domain, args.seeds)}/{args.seeds} |", flush=True)


if __name__ == "__main__":
    main()
