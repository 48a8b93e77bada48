"""Renders: an MP4 with a frame per frame period of simulated time, not blank, and a PNG key frame per step."""

from __future__ import annotations

from dataclasses import replace

import imageio.v2 as imageio
import numpy as np

from tamp_mj import actions as A
from tamp_mj.executor import Executor
from tamp_mj.render import VideoRecorder, draw_state
from tamp_mj.scene import build_scene

FPS = 5.0
WIDTH, HEIGHT = 96, 72


def test_the_video_has_a_frame_per_frame_period_and_its_frames_are_not_blank(instance0, tmp_path):
    scene = build_scene(instance0)
    recorder = VideoRecorder(scene, tmp_path / "run.mp4", tmp_path / "frames", fps=FPS, width=WIDTH, height=HEIGHT)
    executor = Executor(instance0, scene=scene, observer=recorder)
    executor.run([A.move(2, 0), A.extend()])
    recorder.close()
    reader = imageio.get_reader(tmp_path / "run.mp4")
    frames = [frame for frame in reader]
    # One frame at the first control tick after each multiple of the frame period.
    assert len(frames) == recorder.frames == int(executor.data.time * FPS) + 1
    assert frames[0].shape == (HEIGHT, 2 * WIDTH, 3)
    for frame in (frames[0], frames[-1]):
        view, drawing = frame[:, :WIDTH], frame[:, WIDTH:]
        assert view.std() > 10 and drawing.std() > 10
    assert np.abs(frames[0][:, :WIDTH].astype(int) - frames[-1][:, :WIDTH]).mean() > 1  # the arm moved
    keys = sorted((tmp_path / "frames").iterdir())
    assert [k.name for k in keys] == ["step_000.png", "step_001.png"]
    assert imageio.imread(keys[0]).shape == (HEIGHT, 2 * WIDTH, 3)


def test_the_symbolic_drawing_shows_cans_in_red_and_an_arm_in_black_as_deep_as_it_reaches(instance0):
    def colours(state):
        image = draw_state(instance0, state, "", 300, 150).astype(int)
        red = (image[..., 0] > 150) & (image[..., 1] < 80) & (image[..., 2] < 80)
        return red.sum(), (image.sum(axis=-1) < 40).sum()

    safe = instance0.initial
    red, black_safe = colours(safe)
    _, black_deep = colours(replace(safe, arm_y=8.0))
    assert red > 20
    assert black_deep > black_safe + 50  # a longer black bar
