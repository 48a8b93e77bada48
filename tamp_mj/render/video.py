"""The executor's video observer: an MP4 of the overview and the view into the working shelf beside the symbolic drawing, and a PNG key frame per step."""

from __future__ import annotations

import copy
import os
import queue
import threading
from pathlib import Path
from typing import Sequence

import imageio.v2 as imageio
import mujoco
import numpy as np
from PIL import Image

from tamp_mj.executor import StepRecord
from tamp_mj.render.panel import StatePanel
from tamp_mj.render.view import CAMERA, HEIGHT, WIDTH, SceneView, pixels
from tamp_mj.scene import HAND_CAMERA, Scene
from tamp_mj.symbolic_state import SymbolicState

# imageio-ffmpeg starts ffmpeg with preexec_fn=os.setpgrp, to keep Ctrl-C from it. A preexec_fn makes
# subprocess fork and run Python in the child, which can deadlock a process running JAX's threads (JAX
# warns at each such fork). Without it, subprocess starts ffmpeg by vfork and exec and runs no Python in
# the child; Ctrl-C then reaches ffmpeg too, which matters only to a run that is stopping anyway.
os.environ.setdefault("IMAGEIO_FFMPEG_NO_PREVENT_SIGINT", "1")

ENCODER_OPTIONS = ("-preset", "ultrafast", "-threads", "1", "-sws_flags", "neighbor")
"""x264's fastest preset, one thread: a third of the default's CPU time per frame at a slightly higher
PSNR (40.2 dB against 39.5 dB on instance 1's frames) and a file three times larger. It runs in
ffmpeg's own process, beside the renderer, and one thread keeps up with it. The conversion from RGB
to 4:2:0 YUV took as much of ffmpeg's time as x264; taking each 2 x 2 block's chroma from one of its
pixels rather than bicubic filtering costs 4.3 ms a 1920 x 480 frame instead of 4.9 to 5.7, at a
higher PSNR (42.4 dB against 41.9 on 300 of instance 1's Jaco frames: the bicubic filter rings at
the cans' and boards' sharp edges)."""

QUEUED_FRAMES = 8
"""Frames that may wait for the encoder while the next ones render (2.8 MB each at 1920 x 480)."""

PNG_COMPRESSION = 1
"""zlib level of the key frames: level 1 takes half the CPU time of imageio's default for a file a
third larger (16 ms and 149 KB against 31 ms and 111 KB for a 1280 x 480 key frame); lossless either way."""


CAMERAS = (CAMERA, HAND_CAMERA)
"""The views of a frame, left to right: the rack from outside, and the camera riding the lift at the hand."""

MOVING_VIEW_SHRINK = 2
"""The views after the first (the hand camera) move with the arm, so none of their pixels can be
rendered once and reused: they are rendered at half the width and height without multisampling and
shown doubled: 2.7 ms a frame for the Jaco's hand view (instance 1, with its floor bounded and its
cylinders in two stacks, tamp_mj/render/view.py) instead of 86 to 190 ms at 640 x 480 multisampled."""


class VideoRecorder:
    """An executor observer that writes the 3D views beside the symbolic drawing to an MP4, and a PNG per step."""

    def __init__(
        self,
        scene: Scene,
        video: str | Path,
        key_frames: str | Path | None = None,
        fps: float = 30.0,
        width: int = WIDTH,
        height: int = HEIGHT,
        cameras: Sequence[str] = CAMERAS,
    ) -> None:
        if width % 4 or height % 4:
            raise ValueError(f"video frames need sizes that are multiples of 4 (H.264, and the moving views at half size), got {width} x {height}")
        self.scene = scene
        self.frame_period = 1.0 / fps
        self.video = Path(video)
        self.video.parent.mkdir(parents=True, exist_ok=True)
        self.key_frames = Path(key_frames) if key_frames is not None else None
        if self.key_frames is not None:
            self.key_frames.mkdir(parents=True, exist_ok=True)
        plain = copy.deepcopy(scene.model)
        plain.vis.quality.offsamples = 0
        shrunk = (width // MOVING_VIEW_SHRINK, height // MOVING_VIEW_SHRINK)
        self.views = [SceneView(scene.model, width, height, cameras[0])]
        self.views += [SceneView(plain, *shrunk, camera) for camera in cameras[1:]]
        self.width, self.height = width, height
        self._shrunk = np.empty((shrunk[1], shrunk[0], 3), dtype=np.uint8)
        self.writer = _Encoder(imageio.get_writer(
            self.video, fps=fps, codec="libx264", macro_block_size=2, ffmpeg_log_level="error",
            output_params=list(ENCODER_OPTIONS),
        ))
        self.frames = 0
        self.panel = StatePanel(scene.problem, width, height)
        self._drawing = self.panel.draw(scene.problem.initial, "start")
        self._caption = ""

    def begin_step(self, step: int, action: str, predicted: SymbolicState) -> None:
        """Draws the state the step should reach, captioned with the action: once per step, reused by its frames."""
        self._caption = f"step {step}: {action}"
        self._drawing = self.panel.draw(predicted, self._caption)

    def frame(self, data: mujoco.MjData) -> None:
        """Appends one video frame."""
        self.writer.append(self._compose(data))
        self.frames += 1

    def end_step(self, record: StepRecord, data: mujoco.MjData) -> None:
        """Writes the settled step as a key frame, captioned with the mirror's verdict."""
        if self.key_frames is None:
            return
        verdict = "mirror agreed" if record.consistent else f"mirror disagreed on {len(record.mismatches)} fluents"
        self._drawing = self.panel.recaption(f"{self._caption} ({verdict})")
        self.writer.save(self._compose(data), self.key_frames / f"step_{record.step:03d}.png")

    def close(self) -> None:
        """Finishes the video file."""
        self.writer.close()
        for view in self.views:
            view.close()

    def _compose(self, data: mujoco.MjData) -> np.ndarray:
        """A new frame: the 3D views from the left, the drawing on the right."""
        width = self.width
        frame = np.empty((self.height, (len(self.views) + 1) * width, 3), dtype=np.uint8)
        # Every view is drawn before any is read, so that OpenGL fills one while the next is sent (view.py).
        for view in self.views:
            view.draw(data)
        k = MOVING_VIEW_SHRINK
        # The last view drawn is still current: read first, it needs no switch of context.
        for i, view in reversed(list(enumerate(self.views[1:], start=1))):
            image = view.read(out=self._shrunk)
            block = frame[:, i * width : (i + 1) * width]
            # Every k-th row gets each pixel k times side by side, the rows between are copies of it: in whole
            # pixels, two thirds of the time of numpy's repeat along both axes (0.5 against 0.7 ms).
            pixels(block[::k]).reshape(view.height, view.width, k)[...] = pixels(image)[..., None]
            for row in range(1, k):
                block[row::k] = block[::k]
        self.views[0].read(out=frame[:, :width])
        frame[:, len(self.views) * width :] = self._drawing
        return frame


class _Encoder:
    """Feeds frames to a video writer, and writes key frames, from a thread of its own: piping a frame to ffmpeg
    and compressing a PNG overlap rendering the next frame.

    Frames keep their order; an error in the thread surfaces at the next frame or at close."""

    def __init__(self, writer) -> None:
        self.writer = writer
        self.jobs: queue.Queue = queue.Queue(maxsize=QUEUED_FRAMES)
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._run, name="video encoder", daemon=True)
        self.thread.start()

    def append(self, frame: np.ndarray) -> None:
        """Queues one video frame (waits while the queue is full)."""
        self._raise()
        self.jobs.put((frame, None))

    def save(self, image: np.ndarray, path: Path) -> None:
        """Queues one key frame, to be written as a PNG at `path`."""
        self._raise()
        self.jobs.put((image, path))

    def close(self) -> None:
        """Writes what is still queued and finishes the video file."""
        self.jobs.put(None)
        self.thread.join()
        self.writer.close()
        self._raise()

    def _run(self) -> None:
        while (job := self.jobs.get()) is not None:
            if self.error is not None:
                continue
            image, path = job
            try:
                if path is None:
                    self.writer.append_data(image)
                else:
                    Image.fromarray(image).save(path, compress_level=PNG_COMPRESSION)
            except BaseException as error:  # handed to the main thread, which raises it
                self.error = error

    def _raise(self) -> None:
        if self.error is not None:
            raise self.error
