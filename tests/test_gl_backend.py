"""MuJoCo's GL backend: off-screen EGL by default, whichever tamp_mj module a process starts from."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_CHILD = """
import os
import tamp_mj
import mujoco
context = mujoco.GLContext(8, 8)
context.make_current()
context.free()
print(os.environ["MUJOCO_GL"])
"""


def test_a_process_without_mujoco_gl_or_a_display_gets_egl_from_importing_tamp_mj_and_can_render():
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "PYOPENGL_PLATFORM")}
    env["PYTHONPATH"] = str(ROOT)
    done = subprocess.run([sys.executable, "-c", _CHILD], capture_output=True, text=True, cwd=ROOT, env=env, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().splitlines()[-1] == "egl"


def test_a_users_own_gl_backend_is_kept():
    env = {**os.environ, "MUJOCO_GL": "osmesa", "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-c", "import os, tamp_mj; print(os.environ['MUJOCO_GL'])"],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "osmesa"
