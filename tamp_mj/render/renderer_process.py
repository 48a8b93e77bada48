"""The renderer process: composes, encodes and writes a run's frames while the run's own process simulates.

A frame's rendering (OpenGL on the CPU), composing and encoding take several times its physics.
In a thread of the run's process they would wait for the interpreter lock that the executor's
Python holds between physics steps (measured: a frame took the thread 10.7 ms instead of 6.5). In
a process of their own they run beside the physics. The run's process sends each frame's
placements (`placements.py`, 13 KB for instance 1 with the Jaco) and each new drawing of the
symbolic state through a pipe; the pipe's buffer bounds how far the physics may run ahead.

The process is started as `python -m tamp_mj.render.renderer_process RESULTS_FD`, without a fork
that runs Python (the run's process may hold JAX's threads), in a process group of its own: Ctrl-C
reaches the run's process, which decides what happens to the video. It reads messages on its
standard input and writes one result, done or the error that stopped it, to RESULTS_FD.
"""

from __future__ import annotations

import fcntl
import os
import pickle
import select
import signal
import struct
import subprocess
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO, Sequence

import mujoco
import numpy as np

from tamp_mj.errors import RendererError
from tamp_mj.render.placements import Placements

HEADER = struct.Struct("<BI")
"""A message's kind and the length of what follows."""

SETUP, DRAWING, FRAME, KEY_FRAME, CLOSE = range(5)

PIPE_BYTES = 1 << 20
"""The pipe's buffer: about 80 frames of instance 1 that the physics may run ahead of the renderer."""

F_SETPIPE_SZ = getattr(fcntl, "F_SETPIPE_SZ", 1031)

# A process group of its own keeps the terminal's Ctrl-C from the renderer and its ffmpeg, and lets `abort`
# stop both; it stays in the run's session, so that the scheduler shares the CPU out to the run as a whole.
_OWN_PROCESS_GROUP = {"process_group": 0} if sys.version_info >= (3, 11) else {"start_new_session": True}


@dataclass(frozen=True)
class Setup:
    """What the renderer process needs to start: the model, where to write, frame rate and sizes, cameras, the first drawing."""

    model: mujoco.MjModel
    video: Path
    fps: float
    width: int
    height: int
    cameras: tuple[str, ...]
    drawing: np.ndarray


class RendererProcess:
    """A process of its own that renders `model`'s states into an MP4 at `video` and PNG key frames, beside
    `drawing` until another is given."""

    def __init__(
        self, model: mujoco.MjModel, video: Path, fps: float, width: int, height: int, cameras: Sequence[str],
        drawing: np.ndarray,
    ) -> None:
        self.placements = Placements(model)
        self.drawing_shape = (height, width, 3)
        _check_drawing(drawing, self.drawing_shape)
        results, results_for_child = os.pipe()
        env = dict(os.environ)
        # The child imports the tamp_mj that this process runs, wherever sys.path found it.
        here = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join([here, *filter(None, [env.get("PYTHONPATH")])])
        try:
            self.process = subprocess.Popen(
                [sys.executable, "-m", __name__, str(results_for_child)], stdin=subprocess.PIPE, bufsize=0,
                pass_fds=(results_for_child,), env=env, **_OWN_PROCESS_GROUP,
            )
        finally:
            os.close(results_for_child)
        self._results = os.fdopen(results, "rb")
        try:
            fcntl.fcntl(self.process.stdin.fileno(), F_SETPIPE_SZ, PIPE_BYTES)
        except OSError:
            pass  # a smaller pipe only lets the physics run less far ahead
        setup = pickle.dumps(Setup(model, video.resolve(), fps, width, height, tuple(cameras), drawing))
        # The model is megabytes, more than the pipe holds: written by a thread, it does not hold this
        # process back (its planning) until the renderer has started and read it.
        self._closed = False
        message = HEADER.pack(SETUP, len(setup)) + setup
        self._setup = threading.Thread(target=self._write, args=(message,), name="renderer setup", daemon=True)
        self._setup.start()

    def drawing(self, image: np.ndarray) -> None:
        """The drawing that the frames from now on show beside the 3D views."""
        _check_drawing(image, self.drawing_shape)
        self._send(DRAWING, np.ascontiguousarray(image).tobytes())

    def frame(self, data: mujoco.MjData) -> None:
        """Appends a frame of `data`'s state to the video."""
        self._send(FRAME, self.placements.pack(data))

    def key_frame(self, data: mujoco.MjData, path: Path) -> None:
        """Writes a frame of `data`'s state as a PNG at `path`."""
        self._send(KEY_FRAME, pickle.dumps((path.resolve(), self.placements.pack(data))))

    def close(self) -> None:
        """Waits until every frame sent is written and the video finished; raises what stopped the renderer, if anything."""
        if self._closed:
            return
        self._send(CLOSE, b"")
        self.process.stdin.close()
        self._finish()

    def abort(self) -> None:
        """Stops the renderer and its encoder at once, leaving the video unfinished."""
        self._closed = True
        if self.process.poll() is None:
            try:
                os.killpg(self.process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.process.wait()
        self._results.close()

    def _send(self, kind: int, payload: bytes) -> None:
        if self._closed:
            raise RendererError("the renderer process has been closed")
        self._setup.join()
        if select.select([self._results], [], [], 0)[0] or not self._write(HEADER.pack(kind, len(payload)) + payload):
            self._finish()  # the renderer stopped early: say why

    def _write(self, message: bytes) -> bool:
        """Writes a message to the renderer; False if it is gone."""
        try:
            self.process.stdin.write(message)
        except BrokenPipeError:
            return False
        return True

    def _finish(self) -> None:
        """Reads the renderer's result and waits for it to end; raises its error, if any."""
        self._closed = True
        result = self._results.read()
        code = self.process.wait()
        self._results.close()
        if result:
            try:
                outcome = pickle.loads(result)
            except Exception as error:
                raise RendererError(f"the renderer process stopped with an error that could not be read back: {error}") from None
            if isinstance(outcome, BaseException):
                raise outcome
            return
        raise RendererError(f"the renderer process ended with exit code {code} before finishing the video")


def _check_drawing(image: np.ndarray, shape: tuple[int, int, int]) -> None:
    if image.shape != shape or image.dtype != np.uint8:
        raise ValueError(f"a drawing must be {shape} uint8, got {image.shape} {image.dtype}")


def serve(messages: BinaryIO, results: BinaryIO) -> None:
    """The renderer process's loop: reads messages until CLOSE, then writes its result."""
    from tamp_mj.render.compositor import Compositor
    from tamp_mj.render.encoder import Encoder

    kind, payload = _read(messages)
    if kind != SETUP:
        raise RendererError(f"the renderer process expected its setup first, got a message of kind {kind}")
    setup: Setup = pickle.loads(payload)
    placements = Placements(setup.model)
    data = mujoco.MjData(setup.model)
    compositor = Compositor(setup.model, setup.width, setup.height, setup.cameras)
    encoder = Encoder(setup.video, setup.fps)
    drawing = setup.drawing
    while True:
        kind, payload = _read(messages)
        if kind == DRAWING:
            drawing = np.frombuffer(payload, dtype=np.uint8).reshape(drawing.shape)
        elif kind == FRAME:
            placements.unpack(payload, data)
            encoder.append(compositor.compose(data, drawing))
        elif kind == KEY_FRAME:
            path, packed = pickle.loads(payload)
            placements.unpack(packed, data)
            encoder.save(compositor.compose(data, drawing), path)
        elif kind == CLOSE:
            encoder.close()
            compositor.close()
            return
        else:
            raise RendererError(f"the renderer process got a message of unknown kind {kind}")


def _read(messages: BinaryIO) -> tuple[int, bytes]:
    header = messages.read(HEADER.size)
    if len(header) < HEADER.size:
        raise RendererError("the run's process closed the pipe before sending CLOSE")
    kind, length = HEADER.unpack(header)
    payload = messages.read(length)
    if len(payload) < length:
        raise RendererError("the run's process closed the pipe in the middle of a message")
    return kind, payload


def _main(results_fd: int) -> int:
    with os.fdopen(results_fd, "wb") as results:
        try:
            serve(sys.stdin.buffer, results)
        except BaseException as error:  # reported to the run's process, which raises it
            try:
                results.write(pickle.dumps(error))
            except Exception:
                results.write(pickle.dumps(RendererError(f"{type(error).__name__}: {error}")))
            return 1
        results.write(pickle.dumps(None))
    return 0


if __name__ == "__main__":
    # Run as this module's importable copy, not as __main__: the classes pickled back must be found by name.
    from tamp_mj.render.renderer_process import _main as run

    sys.exit(run(int(sys.argv[1])))
