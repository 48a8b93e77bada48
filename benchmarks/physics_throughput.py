"""Physics throughput executing a plan, with and without rendering, beside raw mj_step on the same scene.

    MUJOCO_GL=egl python benchmarks/physics_throughput.py [--instance 1] [--runs 5] [--render-runs 3]

Prints a Markdown table of medians over several runs: plan steps per second, physics steps per
second and the real-time factor (simulated seconds per wall second).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402

from tamp_mj import TampError, load_problem  # noqa: E402
from tamp_mj.executor import CONTROL_PERIOD, Executor  # noqa: E402
from tamp_mj.planners.reference import reference_plan  # noqa: E402
from tamp_mj.scene import build_scene  # noqa: E402


def executed(problem, plan, render: bool) -> dict[str, float]:
    """One execution of the plan; wall time covers physics, reading back and (if asked) rendering,
    not building the scene or pyRDDLGym's simulator."""
    scene = build_scene(problem)
    recorder = None
    with tempfile.TemporaryDirectory() as folder:
        if render:
            from tamp_mj.render import VideoRecorder

            recorder = VideoRecorder(scene, Path(folder) / "run.mp4", Path(folder) / "frames")
        executor = Executor(problem, scene=scene, observer=recorder)
        steps_before, sim_before = executor.timing.physics_steps, executor.data.time
        started = time.perf_counter()
        records = executor.run(plan)
        if recorder is not None:
            recorder.close()
        wall = time.perf_counter() - started
    assert records[-1].goal_reached and all(r.consistent for r in records)
    return {
        "plan_steps": len(records),
        "physics_steps": executor.timing.physics_steps - steps_before,
        "sim": executor.data.time - sim_before,
        "wall": wall,
    }


def raw(problem, physics_steps: int) -> dict[str, float]:
    """The same number of mj_step calls on the same scene, the arm holding its home pose, in the executor's batches."""
    scene = build_scene(problem)
    data = scene.make_data()
    batch = int(round(CONTROL_PERIOD / scene.model.opt.timestep))
    started = time.perf_counter()
    for _ in range(physics_steps // batch):
        mujoco.mj_step(scene.model, data, nstep=batch)
    wall = time.perf_counter() - started
    return {"plan_steps": 0, "physics_steps": physics_steps // batch * batch, "sim": data.time, "wall": wall}


def median_row(name: str, runs: list[dict[str, float]]) -> str:
    wall = statistics.median(r["wall"] for r in runs)
    first = runs[0]
    plan_rate = f"{first['plan_steps'] / wall:.1f}" if first["plan_steps"] else "-"
    return (
        f"| {name} | {plan_rate} | {first['physics_steps'] / wall:,.0f} | {first['sim'] / wall:.1f} | {wall:.2f} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instance", default="1", help="0..3 or the path of an instance file")
    parser.add_argument("--runs", type=int, default=5, help="runs without rendering, at least 1 (a median needs one)")
    parser.add_argument("--render-runs", type=int, default=3, help="runs with rendering, at least 1")
    args = parser.parse_args()
    for option, value in (("--runs", args.runs), ("--render-runs", args.render_runs)):
        if value < 1:
            parser.error(f"{option}: must be at least 1, got {value}")
    try:
        problem = load_problem(args.instance)
    except TampError as error:
        parser.error(f"--instance: {error}")
    plan = reference_plan(problem)
    plain, stepping = [], []
    # Interleaved, so that both see the same load on a shared machine.
    for _ in range(args.runs):
        plain.append(executed(problem, plan, render=False))
        stepping.append(raw(problem, plain[0]["physics_steps"]))
    rendered = [executed(problem, plan, render=True) for _ in range(args.render_runs)]
    timestep_ms = build_scene(problem).model.opt.timestep * 1000
    print(f"instance {problem.name}: reference plan of {len(plan)} steps, {plain[0]['sim']:.1f} s simulated, "
          f"{plain[0]['physics_steps']} physics steps of {timestep_ms:g} ms")
    print(f"medians of {args.runs} runs ({args.render_runs} with rendering)\n")
    print("| run | plan steps/s | physics steps/s | real-time factor | wall s |")
    print("|---|---:|---:|---:|---:|")
    print(median_row("raw mj_step (same scene, same step count)", stepping))
    print(median_row("executor, no rendering", plain))
    print(median_row("executor + 640x480 video at 30 fps", rendered))
    overhead = statistics.median(r["wall"] for r in plain) / statistics.median(r["wall"] for r in stepping)
    print(f"\nexecutor overhead over raw stepping: x{overhead:.2f} wall time")


if __name__ == "__main__":
    main()
