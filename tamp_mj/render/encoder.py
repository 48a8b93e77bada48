"""The video file and the key frames, written from a thread of their own while the next frames render."""

from __future__ import annotations

import os
import queue
import threading
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
from PIL import Image

# imageio-ffmpeg starts ffmpeg with preexec_fn=os.setpgrp, to keep Ctrl-C from it. A preexec_fn makes
# subprocess fork and run Python in the child, which can deadlock a process running JAX's threads (JAX
# warns at each such fork). Without it, subprocess starts ffmpeg by vfork and exec and runs no Python in
# the child. The renderer process that runs the encoder is in a process group of its own, which the
# terminal's Ctrl-C does not reach, and ffmpeg is in it too.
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


class Encoder:
    """Feeds frames to an H.264 MP4 at `video`, and writes key frames as PNGs, from a thread of its own: piping
    a frame to ffmpeg and compressing a PNG overlap rendering the next frame.

    Frames keep their order; an error in the thread surfaces at the next frame or at close."""

    def __init__(self, video: Path, fps: float) -> None:
        self.writer = imageio.get_writer(
            video, fps=fps, codec="libx264", macro_block_size=2, ffmpeg_log_level="error",
            output_params=list(ENCODER_OPTIONS),
        )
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
