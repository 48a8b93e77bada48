"""Rendering beside JAX starts ffmpeg without a fork that runs Python in the child: no deadlock risk, no JAX warning."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

RENDER_BESIDE_JAX = """
import os, sys, warnings
os.environ["MUJOCO_GL"] = "egl"
warnings.simplefilter("always")
import jax.numpy as jnp
jnp.ones(3).block_until_ready()  # JAX's threads are running, as in a jaxplan run
os.register_at_fork(before=lambda: print("a fork ran Python's fork hooks", file=sys.stderr))
from pathlib import Path
from tamp_mj import load_problem
from tamp_mj.executor import Executor
from tamp_mj.planners.reference import reference_plan
from tamp_mj.render import VideoRecorder
from tamp_mj.scene import build_scene

problem = load_problem(0)
scene = build_scene(problem)
recorder = VideoRecorder(scene, Path(sys.argv[1]) / "run.mp4", Path(sys.argv[1]) / "frames")
Executor(problem, scene=scene, observer=recorder).run(reference_plan(problem)[:2])
recorder.close()
print(recorder.frames)
"""


def test_rendering_in_a_process_running_jax_forks_nothing_and_warns_nothing(tmp_path):
    done = subprocess.run(
        [sys.executable, "-c", RENDER_BESIDE_JAX, str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert int(done.stdout) > 0 and (tmp_path / "run.mp4").stat().st_size > 0
    assert "fork" not in done.stderr, done.stderr
