"""The physical mirror over the legal instance space: reference plans of instances drawn from each region of
tamp_mj.generator.SPACE (and the paper's four instances) executed in physics, without rendering.

    python benchmarks/physics_space.py [--seeds 5] [--arm gantry|jaco]

Prints a Markdown table per region: instances drawn, refused by the arm's limits and planned, plans refused
by the arm's limits (tamp_mj.realisable.check_plan; they are not executed), plan steps, the share of steps at which
physics agreed, goals reached in physics, the largest position error at any step (RDDL units) and the
wall time of physics per plan step; a plan that physics stops is named on stderr. The seeds are those
of tests/test_legal_space.py.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from tamp_mj import load_problem
from tamp_mj.arms import ARMS, DEFAULT_ARM
from tamp_mj.episode import FAILURES, ExecutorWorld, Stop, run_episode
from tamp_mj.errors import InstanceError, PhysicsError, PlanningError, PreconditionError, StateError
from tamp_mj.executor import Executor
from tamp_mj.generator import SPACE, generate_instance
from tamp_mj.planners.base import PlanResult
from tamp_mj.planners.reference import reference_plan
from tamp_mj.problem import Problem
from tamp_mj.realisable import check_plan


def position_error(record) -> float:
    """The largest difference between a predicted and a physical position at one step."""
    return max(
        abs(float(value) - float(record.physical[name]))
        for name, value in record.predicted.items()
        if not isinstance(value, bool)
    )


def measure(name: str, problems: list[Problem], arm: str) -> dict[str, float]:
    """Executes each problem's reference plan through the episode loop with `arm`; the totals of one row.

    A plan that physics stops (a blow-up) counts with the steps it ran and no goal; it is named on stderr,
    as is an instance the arm's limits refuse and a step the arm refused."""
    row = {"drawn": len(problems), "refused": 0, "planned": 0, "plans refused": 0, "steps": 0, "consistent": 0, "goals": 0, "error": 0.0, "wall": 0.0}
    for problem in problems:
        try:
            world = ExecutorWorld.build(problem, arm=arm)
        except InstanceError as error:
            print(f"{name}: refused: {error}", file=sys.stderr, flush=True)
            row["refused"] += 1
            continue
        except PhysicsError as error:  # the scene blew up while settling, before the first step
            print(f"{name}: {problem.instance_path.name}: {error}", file=sys.stderr, flush=True)
            continue
        try:
            plan = reference_plan(problem)
        except PlanningError:
            continue
        row["planned"] += 1
        try:
            check_plan(problem, plan, arm)
        except PreconditionError as error:
            print(f"{name}: {problem.instance_path.name}: plan refused: {error}", file=sys.stderr, flush=True)
            row["plans refused"] += 1
            continue
        started = time.perf_counter()
        try:
            given = PlanResult("given", list(plan), 0.0)
            episode = run_episode(world, lambda state, plans: given, horizon=max(problem.horizon, len(plan)))
            executor = world.executor
        except PhysicsError as error:  # the scene blew up while settling, before the first step
            print(f"{name}: {problem.instance_path.name}: {error}", file=sys.stderr, flush=True)
            continue
        row["wall"] += time.perf_counter() - started
        records = [step.record for step in episode.steps]
        for record in records:
            if any(m.when.startswith("refused") for m in record.mismatches):
                print(f"{name}: {problem.instance_path.name}: step {record.step} {record.action}: {record.outcome}", file=sys.stderr, flush=True)
        row["steps"] += len(records)
        row["consistent"] += sum(r.consistent for r in records)
        row["goals"] += episode.stop is Stop.GOAL and goal_in_physics(executor)
        row["error"] = max([row["error"], *map(position_error, records)])
        if episode.stop in FAILURES:
            print(f"{name}: {problem.instance_path.name}: {episode.reason}", file=sys.stderr, flush=True)
    return row


def goal_in_physics(executor: Executor) -> bool:
    """Whether the state physics is in is a goal state (False if it is in none)."""
    try:
        return executor.read_state().goal_reached()
    except StateError:
        return False


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="instances per region (seeds 0..N-1)")
    parser.add_argument("--arm", choices=ARMS, default=DEFAULT_ARM)
    args = parser.parse_args()
    print(f"arm: {args.arm}\n")
    print("| region | drawn | refused by the arm's limits | planned | plans refused by the arm's limits | plan steps | consistent steps | goal in physics | max position error | ms per plan step |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    total = {"steps": 0, "wall": 0.0, "error": 0.0, "consistent": 0}
    with tempfile.TemporaryDirectory() as folder:
        regions = {"paper instances 0-3": [load_problem(i) for i in range(4)]}
        for name, spec in SPACE.items():
            paths = [generate_instance(seed, Path(folder) / f"{len(regions)}_{seed}.rddl", spec) for seed in range(args.seeds)]
            regions[name] = [load_problem(path) for path in paths]
        for name, problems in regions.items():
            row = measure(name, problems, args.arm)
            for key in ("steps", "wall", "consistent"):
                total[key] += row[key]
            total["error"] = max(total["error"], row["error"])
            share = 100.0 * row["consistent"] / row["steps"] if row["steps"] else 0.0
            per_step = 1000.0 * row["wall"] / row["steps"] if row["steps"] else 0.0
            print(
                f"| {name} | {row['drawn']} | {row['refused']} | {row['planned']} | {row['plans refused']} | {row['steps']} | {share:.1f} % | "
                f"{row['goals']}/{row['planned'] - row['plans refused']} | {row['error']:.4f} | {per_step:.0f} |",
                flush=True,
            )
    print(
        f"\nall regions: {total['steps']} plan steps, {total['consistent']} consistent, largest position error "
        f"{total['error']:.4f} units, {1000.0 * total['wall'] / max(total['steps'], 1):.0f} ms of physics per plan step"
    )


if __name__ == "__main__":
    main()
