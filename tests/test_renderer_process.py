"""The renderer process: the frames it renders from placements are the run's own, its errors reach the run, and it stops when the run stops."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
import pytest

from tamp_mj import actions as A
from tamp_mj.errors import RendererError
from tamp_mj.executor import Executor
from tamp_mj.render import VideoRecorder, draw_state
from tamp_mj.render.compositor import Compositor
from tamp_mj.render.encoder import Encoder
from tamp_mj.render.placements import Placements
from tamp_mj.render.video import CAMERAS
from tamp_mj.render.view import SceneView
from tamp_mj.scene import build_scene

ROOT = Path(__file__).resolve().parent.parent
FPS = 5.0
WIDTH, HEIGHT = 96, 72


class Frames:
    """An observer that keeps a copy of the data of every frame and key frame the executor shows it."""

    frame_period = 1.0 / FPS

    def __init__(self) -> None:
        self.data: list[mujoco.MjData] = []

    def begin_step(self, step, action, predicted) -> None:
        pass

    def frame(self, data: mujoco.MjData) -> None:
        self.data.append(_copy(data))

    def end_step(self, record, data) -> None:
        pass


def _copy(data: mujoco.MjData) -> mujoco.MjData:
    copied = mujoco.MjData(data.model)
    mujoco.mj_copyData(copied, data.model, data)
    return copied


def test_a_state_unpacked_from_its_placements_renders_as_the_simulated_state_itself(instance0):
    scene = build_scene(instance0, "jaco")
    frames = Frames()
    Executor(instance0, scene=scene, observer=frames).run([A.move(2, 0), A.extend()])
    placements = Placements(scene.model)
    views = [SceneView(scene.model, WIDTH, HEIGHT, camera) for camera in CAMERAS]
    blank = mujoco.MjData(scene.model)
    for data in frames.data[:: max(1, len(frames.data) // 4)]:
        placements.unpack(placements.pack(data), blank)
        for view in views:
            assert np.array_equal(view.render(blank), view.render(data))
    for view in views:
        view.close()


class Tee(Frames):
    """An observer that hands every call on to a recorder and keeps, in order, each frame's data and each step's drawing."""

    def __init__(self, recorder: VideoRecorder, problem) -> None:
        super().__init__()
        self.recorder, self.problem = recorder, problem
        self.shown: list = [draw_state(problem, problem.initial, "start", WIDTH, HEIGHT)]

    def begin_step(self, step, action, predicted) -> None:
        self.recorder.begin_step(step, action, predicted)
        self.shown.append(draw_state(self.problem, predicted, f"step {step}: {action}", WIDTH, HEIGHT))

    def frame(self, data) -> None:
        self.recorder.frame(data)
        self.shown.append(_copy(data))


def test_the_renderer_processs_video_is_byte_for_byte_the_one_encoded_in_the_runs_own_process(instance0, tmp_path):
    scene = build_scene(instance0)
    recorder = VideoRecorder(scene, tmp_path / "process.mp4", fps=FPS, width=WIDTH, height=HEIGHT)
    tee = Tee(recorder, instance0)
    Executor(instance0, scene=scene, observer=tee).run([A.move(2, 0), A.extend()])
    recorder.close()
    compositor = Compositor(scene.model, WIDTH, HEIGHT, CAMERAS)
    encoder = Encoder(tmp_path / "here.mp4", FPS)
    for shown in tee.shown:
        if isinstance(shown, np.ndarray):
            drawing = shown
        else:
            encoder.append(compositor.compose(shown, drawing))
    encoder.close()
    compositor.close()
    assert recorder.frames > 3
    assert (tmp_path / "process.mp4").read_bytes() == (tmp_path / "here.mp4").read_bytes()


def test_an_error_in_the_renderer_process_is_raised_in_the_run_with_its_own_type_and_message(instance0, tmp_path):
    scene = build_scene(instance0)
    recorder = VideoRecorder(scene, tmp_path / "run.mp4", fps=FPS, width=WIDTH, height=HEIGHT,
                             cameras=("front_three_quarter", "no_such_camera"))
    with pytest.raises(ValueError, match="no camera named 'no_such_camera'"):
        Executor(instance0, scene=scene, observer=recorder).run([A.move(2, 0)])
        recorder.close()
    assert recorder.renderer.process.poll() is not None


def test_a_renderer_process_that_dies_is_reported_with_its_exit_code(instance0, tmp_path):
    scene = build_scene(instance0)
    recorder = VideoRecorder(scene, tmp_path / "run.mp4", fps=FPS, width=WIDTH, height=HEIGHT)
    recorder.renderer.process.kill()
    recorder.renderer.process.wait()
    with pytest.raises(RendererError, match="exit code -9"):
        Executor(instance0, scene=scene, observer=recorder).run([A.move(2, 0)])
        recorder.close()


def test_aborting_stops_the_renderer_and_its_encoder_at_once(instance0, tmp_path):
    scene = build_scene(instance0)
    recorder = VideoRecorder(scene, tmp_path / "run.mp4", fps=FPS, width=WIDTH, height=HEIGHT)
    Executor(instance0, scene=scene, observer=recorder).run([A.move(2, 0)])
    group = recorder.renderer.process.pid
    recorder.abort()
    assert recorder.renderer.process.returncode == -signal.SIGKILL
    _wait_until_gone(group)


def _wait_until_gone(group: int) -> None:
    """Fails unless every process of the process group (the renderer and its ffmpeg) has gone within 10 s."""
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    pytest.fail(f"processes of the renderer's group {group} still run")


def _renderer_groups() -> set[int]:
    """The process groups of the renderer processes running now."""
    groups = set()
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and b"tamp_mj.render.renderer_process" in (entry / "cmdline").read_bytes():
                groups.add(os.getpgid(int(entry.name)))
        except (OSError, ProcessLookupError):
            continue
    return groups


@pytest.mark.skipif(not Path("/proc/self/maps").is_file(), reason="needs Linux's /proc")
def test_ctrl_c_while_the_video_renders_stops_the_run_and_its_renderer_and_leaves_out_as_it_was(tmp_path):
    out = tmp_path / "out"
    before = _renderer_groups()
    child = subprocess.Popen(
        [sys.executable, "-m", "tamp_mj.run", "instance=0", "--plan", "reference", "arm=gantry", f"out={out}"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "MUJOCO_GL": "egl", "PYTHONUNBUFFERED": "1"},
    )
    try:
        for line in child.stdout:
            if line.split()[:2] == ["2", "move(0,"]:  # two steps executed: the renderer has frames to render
                break
        renderers = _renderer_groups() - before
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=60)
    finally:
        child.kill()
    assert child.returncode == 130, err
    assert len(renderers) == 1
    _wait_until_gone(renderers.pop())
    assert not out.exists() or not any(out.iterdir())
