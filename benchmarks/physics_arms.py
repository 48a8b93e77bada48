"""The Jaco beside the gantry: one plan executed by each arm, in one run, without rendering.

    MUJOCO_GL=egl python benchmarks/physics_arms.py [--instance 1] [--runs 3] [--job-render true|false]

Prints a Markdown table of medians over the runs, per arm: plan steps per second, physics steps per
second, the real-time factor (simulated seconds per wall second), the share of the executor's wall
time spent planning the arm's motion (IK and the clearance check) and stepping physics, and for the
Jaco the IK milliseconds per waypoint solved and the check milliseconds per pose. The first run of
each arm starts with an empty IK cache (a fresh scene); the others reuse that scene's cache, as a
closed-loop run or a second episode does, and the table shows both. Then it runs the main job,
`python -m tamp_mj.run instance=N arm=A` (reference plan, video unless --job-render false), once per
arm in a fresh process, and prints its time split from report.json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from tamp_mj import load_problem  # noqa: E402
from tamp_mj.arms import ARMS  # noqa: E402
from tamp_mj.executor import Executor  # noqa: E402
from tamp_mj.planners.reference import reference_plan  # noqa: E402
from tamp_mj.scene import build_scene  # noqa: E402


def executed(problem, plan, scene) -> dict[str, float]:
    """One execution of the plan on `scene`; wall time covers the executor's steps, not building the scene."""
    ik = getattr(scene.rig, "ik", None)
    checker = getattr(scene.rig, "clearance", None)
    before = (ik.solves, ik.seconds, checker.checks, checker.seconds) if ik is not None else None
    executor = Executor(problem, scene=scene)
    steps_before, sim_before = executor.timing.physics_steps, executor.data.time
    started = time.perf_counter()
    records = executor.run(plan)
    wall = time.perf_counter() - started
    row = {
        "plan_steps": len(records),
        "consistent": sum(r.consistent for r in records),
        "goal": records[-1].goal_reached,
        "physics_steps": executor.timing.physics_steps - steps_before,
        "sim": executor.data.time - sim_before,
        "wall": wall,
        "motion": executor.timing.motion,
    }
    if before is not None:
        row["solves"] = ik.solves - before[0]
        row["ik_ms"] = 1000 * (ik.seconds - before[1]) / max(1, row["solves"])
        row["checks"] = checker.checks - before[2]
        row["check_ms"] = 1000 * (checker.seconds - before[3]) / max(1, row["checks"])
    return row


def table_row(arm: str, label: str, runs: list[dict[str, float]]) -> str:
    median = lambda key: statistics.median(r[key] for r in runs)  # noqa: E731
    wall, first = median("wall"), runs[0]
    ik = f"{median('ik_ms'):.2f} ({first['solves']})" if "ik_ms" in first else "-"
    check = f"{median('check_ms'):.2f} ({first['checks']})" if "check_ms" in first else "-"
    motion = median("motion")
    return (
        f"| {arm} | {label} | {first['plan_steps'] / wall:.2f} | {first['physics_steps'] / wall:,.0f} | {first['sim'] / wall:.1f} "
        f"| {wall:.2f} | {100 * motion / wall:.0f} % | {100 * (wall - motion) / wall:.0f} % | {ik} | {check} "
        f"| {first['consistent']}/{first['plan_steps']}, goal {'yes' if first['goal'] else 'no'} |"
    )


def main_job(instance: str, arm: str, render: bool) -> str:
    """One `tamp_mj.run` in a fresh process: its wall time and report.json's split, as a table row."""
    with tempfile.TemporaryDirectory() as folder:
        command = [sys.executable, "-m", "tamp_mj.run", f"instance={instance}", f"arm={arm}",
                   f"render={'true' if render else 'false'}", f"out={folder}"]
        started = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True, cwd=Path(__file__).resolve().parent.parent)
        wall = time.perf_counter() - started
        report = json.loads((Path(folder) / "report.json").read_text())
    split = report["wall_seconds"]
    rest = wall - split["planning"] - split["physics"] - split["rendering"]
    return (
        f"| {arm} | {wall:.1f} | {split['planning']:.2f} | {split['physics']:.1f} | {split['rendering']:.1f} | {rest:.1f} "
        f"| {report['consistent_steps']}/{report['steps']} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instance", default="1")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--job-render", choices=("true", "false"), default="true", help="the main job writes its video")
    args = parser.parse_args()
    problem = load_problem(args.instance)
    plan = reference_plan(problem)
    print(f"instance {args.instance}: reference plan of {len(plan)} steps, {args.runs} runs per arm\n")
    print("| arm | IK cache | plan steps/s | physics steps/s | real-time factor | wall s | motion planning | physics and read-back | IK ms / waypoint (solves) | check ms / pose (poses) | mirror |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for arm in ARMS:
        scene = build_scene(problem, arm)
        cold = [executed(problem, plan, scene)]
        warm = [executed(problem, plan, scene) for _ in range(max(0, args.runs - 1))]
        print(table_row(arm, "cold", cold), flush=True)
        if warm:
            print(table_row(arm, "warm", warm), flush=True)
    print(f"\nthe main job, python -m tamp_mj.run instance={args.instance} render={args.job_render}:\n")
    print("| arm | wall s | planning s | physics s | rendering s | start-up and writing s | mirror |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for arm in ARMS:
        print(main_job(args.instance, arm, args.job_render == "true"), flush=True)


if __name__ == "__main__":
    main()
