"""Rendering speed and the main job's time split, the current recorder beside the previous one, in one run.

    MUJOCO_GL=egl python benchmarks/render_throughput.py [--instance 1] [--runs 3] [--plan jaxplan]

Part 1 executes the instance's reference plan in physics with each recorder and without one
(interleaved, so that all see the same load on a shared machine) and prints medians of what video
adds to the run: frames per second, milliseconds per frame, wall and CPU seconds per second of
video (the run without video taken off; CPU includes the renderer's and ffmpeg's processes), and how far the new frames
are from the old ones. Whatever the recorder does in threads or processes is counted. Part 2 runs the main job
(`python -m tamp_mj.run instance=N --plan P arm=gantry`) with each recorder, each in a fresh process, and
prints its time split from report.json. The previous recorder is reproduced below as it was: a full multisampled render of
every frame, a new matplotlib figure per drawing, x264's default preset, PNGs at zlib's default
level.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import imageio.v2 as imageio  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

import tamp_mj.render  # noqa: E402
from tamp_mj import load_problem  # noqa: E402
from tamp_mj.executor import Executor  # noqa: E402
from tamp_mj.planners.reference import reference_plan  # noqa: E402
from tamp_mj.render import SceneView, VideoRecorder, draw_state  # noqa: E402
from tamp_mj.run import main as run_main  # noqa: E402
from tamp_mj.scene import build_scene  # noqa: E402


def previous_renderer(model: mujoco.MjModel, width: int, height: int) -> mujoco.Renderer:
    """The previous recorder's renderer: every frame rendered whole and multisampled, without shadows or reflections."""
    renderer = mujoco.Renderer(model, height, width)
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
    return renderer


class PreviousRecorder:
    """The video recorder as it was before this benchmark's changes (kept here to measure against)."""

    def __init__(self, scene, video, key_frames=None, fps=30.0, width=640, height=480, camera="front_three_quarter"):
        self.scene = scene
        self.frame_period = 1.0 / fps
        self.width, self.height, self.camera = width, height, camera
        self.video = Path(video)
        self.video.parent.mkdir(parents=True, exist_ok=True)
        self.key_frames = Path(key_frames) if key_frames is not None else None
        if self.key_frames is not None:
            self.key_frames.mkdir(parents=True, exist_ok=True)
        self.renderer = previous_renderer(scene.model, width, height)
        self.writer = imageio.get_writer(self.video, fps=fps, codec="libx264", macro_block_size=2, ffmpeg_log_level="error")
        self.frames = 0
        self._panel = draw_state(scene.problem, scene.problem.initial, "start", width, height)
        self._predicted = scene.problem.initial
        self._caption = ""

    def begin_step(self, step, action, predicted):
        self._predicted = predicted
        self._caption = f"step {step}: {action}"
        self._panel = draw_state(self.scene.problem, predicted, self._caption, self.width, self.height)

    def frame(self, data):
        self.writer.append_data(self._compose(data))
        self.frames += 1

    def end_step(self, record, data):
        if self.key_frames is None:
            return
        verdict = "mirror agreed" if record.consistent else f"mirror disagreed on {len(record.mismatches)} fluents"
        self._panel = draw_state(self.scene.problem, self._predicted, f"{self._caption} ({verdict})", self.width, self.height)
        imageio.imwrite(self.key_frames / f"step_{record.step:03d}.png", self._compose(data))

    def close(self):
        self.writer.close()
        self.renderer.close()

    def _compose(self, data):
        self.renderer.update_scene(data, camera=self.camera)
        return np.concatenate([self.renderer.render(), self._panel], axis=1)


RECORDERS = {"previous": PreviousRecorder, "current": VideoRecorder}


def keep_states(recorder, every: int) -> list[mujoco.MjData]:
    """Makes the recorder keep a copy of the state of every `every`-th frame it is given; returns the list.

    The current recorder renders in a process of its own, so the views compared are rendered from these
    states afterwards, each recorder's way, outside the timed run."""
    kept: list[mujoco.MjData] = []
    frame, count = recorder.frame, [0]

    def keeping(data):
        if count[0] % every == 0:
            copy = mujoco.MjData(data.model)
            mujoco.mj_copyData(copy, data.model, data)
            kept.append(copy)
        count[0] += 1
        frame(data)

    recorder.frame = keeping
    return kept


def overview(kind: str, model: mujoco.MjModel, states: list[mujoco.MjData]) -> list[np.ndarray]:
    """The 3D overview of each state as recorder `kind` renders it."""
    if kind == "previous":
        renderer = previous_renderer(model, 640, 480)
        images = []
        for data in states:
            renderer.update_scene(data, camera="front_three_quarter")
            images.append(renderer.render())
        renderer.close()
        return images
    view = SceneView(model, 640, 480, "front_three_quarter")
    images = [view.render(data) for data in states]
    view.close()
    return images


def cpu_seconds() -> float:
    """CPU time of this process (the renderer's threads included) and of its finished children (ffmpeg)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def executed(problem, plan, kind: str | None) -> dict:
    """One execution of the plan with recorder `kind` or none: its wall and CPU seconds, from making the recorder
    (or the executor, without one) to the finished video file."""
    scene = build_scene(problem)
    with tempfile.TemporaryDirectory() as folder:
        cpu_before, started = cpu_seconds(), time.perf_counter()
        recorder = RECORDERS[kind](scene, Path(folder) / "run.mp4", Path(folder) / "frames") if kind else None
        states = keep_states(recorder, every=30) if recorder else []
        executor = Executor(problem, scene=scene, observer=recorder)
        executor.run(plan)
        if recorder is not None:
            recorder.close()
        wall, cpu = time.perf_counter() - started, cpu_seconds() - cpu_before
        size = (Path(folder) / "run.mp4").stat().st_size if recorder else 0
    views = overview(kind, scene.model, states) if recorder else []
    return {"frames": recorder.frames if recorder else 0, "wall": wall, "cpu": cpu, "views": views, "bytes": size}


def frame_table(problem, plan, runs: int) -> None:
    kinds = [None, *RECORDERS]
    results = {kind: [] for kind in kinds}
    for _ in range(runs):
        for kind in kinds:  # interleaved: every setting sees the same load
            results[kind].append(executed(problem, plan, kind))
    frames = results["current"][0]["frames"]
    seconds_of_video = frames / 30.0
    baseline_wall = statistics.median(r["wall"] for r in results[None])
    baseline_cpu = statistics.median(r["cpu"] for r in results[None])
    print(f"instance {problem.name}: reference plan of {len(plan)} steps, {frames} frames (640x480 3D view beside a "
          f"640x480 drawing, 30 per simulated second); medians of {runs} runs\n")
    print("| recorder | frames/s | ms/frame | wall s per video s | CPU s per video s (ffmpeg included) | video MB |")
    print("|---|---:|---:|---:|---:|---:|")
    rows = {}
    for kind in RECORDERS:
        runs_of = results[kind]
        wall = statistics.median(r["wall"] for r in runs_of) - baseline_wall
        cpu = statistics.median(r["cpu"] for r in runs_of) - baseline_cpu
        rows[kind] = (wall, cpu)
        print(f"| {kind} | {frames / wall:.1f} | {1000 * wall / frames:.1f} | {wall / seconds_of_video:.3f} | "
              f"{cpu / seconds_of_video:.3f} | {runs_of[0]['bytes'] / 1e6:.2f} |")
    print(f"\nspeed-up per rendered second: x{rows['previous'][0] / rows['current'][0]:.2f} in wall time, "
          f"x{rows['previous'][1] / rows['current'][1]:.2f} in CPU time (each: the same run without video taken off; "
          f"that run took {baseline_wall:.2f} s, {baseline_cpu:.2f} s of CPU)")
    old, new = results["previous"][0]["views"], results["current"][0]["views"]
    differences = [np.abs(a.astype(int) - b.astype(int)) for a, b in zip(old, new)]
    print(f"3D views compared at {len(differences)} frames (every 30th): mean absolute difference "
          f"{np.mean([d.mean() for d in differences]):.3f} of 255; pixels differing by more than 32: "
          f"{100 * np.mean([(d.max(axis=2) > 32).mean() for d in differences]):.2f} %")


def job_table(instance: str, plan: str, runs: int) -> None:
    """The main job with each recorder, each run in a fresh process so that neither inherits the other's JAX compilation."""
    print(f"\nthe main job, python -m tamp_mj.run instance={instance} --plan {plan}; medians of {runs} runs\n")
    print("| recorder | total s | planning s | physics s | rendering s | frames | rendering ms/frame |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    results = {kind: [] for kind in RECORDERS}
    for _ in range(runs):
        for kind in RECORDERS:
            with tempfile.TemporaryDirectory() as folder:
                command = [sys.executable, __file__, "--as-job", kind, "--instance", instance, "--plan", plan, "--out", folder]
                started = time.perf_counter()
                finished = subprocess.run(command, capture_output=True, text=True)
                total = time.perf_counter() - started
                if finished.returncode != 0:
                    raise SystemExit(f"the main job failed with the {kind} recorder:\n{finished.stderr[-2000:]}")
                report = json.loads((Path(folder) / "report.json").read_text())
                frames = imageio.get_reader(Path(folder) / "run.mp4").count_frames()
            results[kind].append((total, report["wall_seconds"], frames))
    for kind, runs_of in results.items():
        total = statistics.median(r[0] for r in runs_of)
        planning, physics, rendering = (statistics.median(r[1][k] for r in runs_of) for k in ("planning", "physics", "rendering"))
        frames = runs_of[0][2]
        print(f"| {kind} | {total:.1f} | {planning:.1f} | {physics:.1f} | {rendering:.1f} | {frames} | {1000 * rendering / frames:.1f} |")


def as_job(kind: str, instance: str, plan: str, out: str) -> int:
    """`python -m tamp_mj.run instance=... --plan ... out=...` with recorder `kind`."""
    tamp_mj.render.VideoRecorder = RECORDERS[kind]  # run.py imports it from tamp_mj.render when it renders
    # The gantry, as when this benchmark's tables were measured (the command line's default is now the Jaco).
    return run_main([f"instance={instance}", "--plan", plan, "arm=gantry", f"out={out}"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instance", default="1")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--plan", default="jaxplan", help="the planner of the main job (part 2)")
    parser.add_argument("--job-runs", type=int, default=1, help="runs of the main job per recorder (0: skip part 2)")
    parser.add_argument("--as-job", choices=sorted(RECORDERS), help=argparse.SUPPRESS)
    parser.add_argument("--out", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.as_job:
        raise SystemExit(as_job(args.as_job, args.instance, args.plan, args.out))
    problem = load_problem(args.instance)
    frame_table(problem, reference_plan(problem), args.runs)
    if args.job_runs:
        job_table(args.instance, args.plan, args.job_runs)


if __name__ == "__main__":
    main()
