"""The random-plan baseline: open-loop random plans run in pyRDDLGym, the yardstick a planner's claim must beat.

    python benchmarks/random_plan.py [--instances 0,1,2,3] [--domains deterministic,concurrent] [--seeds 30]
    python benchmarks/random_plan.py --rl [--instances 0,2] [--domains deterministic,stochastic] [--seeds 20]

The plans are the `random` planner's (tamp_mj/planners/random_plan.py): in a concurrent domain
each boolean action on with probability 1/2 and each move drawn from N(0, 1) every step; in a
sequential one one random primitive a step. A plan is 200 steps, run open loop from the
instance's initial state; it succeeds if a step earns the goal reward.

`--rl` measures the random row of the RL comparison (docs/rl.md) the way its learners are
evaluated (tamp_mj.rl.evaluate.rollout): episodes of the symbolic Gymnasium environment from
reset(seed=0..N-1), each step a primitive drawn uniformly from the learners' discrete action
space (seeded per episode), until the goal or the environment's horizon.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tamp_mj import load_problem  # noqa: E402
from tamp_mj.planners.random_plan import STEPS, plan_random  # noqa: E402


def solved(instance: str, domain: str, seeds: int) -> int:
    """How many of `seeds` random plans reach the goal on one instance."""
    problem = load_problem(int(instance) if instance.isdigit() else instance, domain)
    return sum(plan_random(problem, None, seed).info["success"] for seed in range(seeds))


class RandomPolicy:
    """A policy with the learners' predict() that draws each action uniformly from the action space."""

    def __init__(self, space, seed: int) -> None:
        self.space = space
        self.space.seed(seed)

    def predict(self, observation, deterministic: bool = True):
        return self.space.sample(), None


def rl_row(instance: str, domain: str, seeds: int) -> str:
    """Random-policy episodes in the RL environment: goals reached, and the median steps of those that reached it."""
    import statistics

    from tamp_mj.rl.evaluate import rollout
    from tamp_mj.rl.train import make_env

    env = make_env(instance, domain)
    episodes = [rollout(RandomPolicy(env.action_space, seed), env, seed) for seed in range(seeds)]
    env.close()
    won = [e["steps"] for e in episodes if e["success"]]
    return f"{len(won)}/{seeds}" + (f", {statistics.median(won):g} steps" if won else "")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", default="0,1,2,3")
    parser.add_argument("--domains", default="deterministic,concurrent")
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--rl", action="store_true", help="random policies in the RL environment (docs/rl.md)")
    args = parser.parse_args()
    if args.rl:
        print("| instance | domain | random policy reaching the goal (symbolic environment) |")
        print("|---|---|---|")
        for domain in args.domains.split(","):
            for instance in args.instances.split(","):
                print(f"| {instance} | {domain} | {rl_row(instance, domain, args.seeds)} |", flush=True)
        return
    print(f"| instance | domain | random plans reaching the goal (of {args.seeds}, {STEPS} steps, open loop) |")
    print("|---|---|---|")
    for domain in args.domains.split(","):
        for instance in args.instances.split(","):
            print(f"| {instance} | {domain} | {solved(instance, domain, args.seeds)}/{args.seeds} |", flush=True)


if __name__ == "__main__":
    main()
