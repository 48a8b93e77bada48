"""The executor's video observer: an MP4 of the overview and the view into the working shelf beside the symbolic drawing, and a PNG key frame per step."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import mujoco

from tamp_mj.render.compositor import check_frame_size
from tamp_mj.render.panel import StatePanel
from tamp_mj.render.renderer_process import RendererProcess
from tamp_mj.render.view import CAMERA, HEIGHT, WIDTH
from tamp_mj.scene import HAND_CAMERA, Scene
from tamp_mj.symbolic_state import SymbolicState

if TYPE_CHECKING:
    from tamp_mj.executor import StepRecord

CAMERAS = (CAMERA, HAND_CAMERA)
"""The views of a frame, left to right: the rack from outside, and the camera riding the lift at the hand."""


class VideoRecorder:
    """An executor observer that writes the 3D views beside the symbolic drawing to an MP4, and a PNG per step.

    The frames are rendered and encoded in a process of their own (renderer_process.py) while the
    physics goes on; the drawings of the symbolic state are made here, once per step."""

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
        check_frame_size(width, height)  # here, before the renderer process starts
        self.scene = scene
        self.frame_period = 1.0 / fps
        self.video = Path(video)
        self.video.parent.mkdir(parents=True, exist_ok=True)
        self.key_frames = Path(key_frames) if key_frames is not None else None
        if self.key_frames is not None:
            self.key_frames.mkdir(parents=True, exist_ok=True)
        self.frames = 0
        self.panel = StatePanel(scene.problem, width, height)
        self.renderer = RendererProcess(scene.model, self.video, fps, width, height, cameras,
                                        self.panel.draw(scene.problem.initial, "start"))
        self._caption = ""

    def begin_step(self, step: int, action: str, predicted: SymbolicState) -> None:
        """Draws the state the step should reach, captioned with the action: once per step, shown by its frames."""
        self._caption = f"step {step}: {action}"
        self.renderer.drawing(self.panel.draw(predicted, self._caption))

    def frame(self, data: mujoco.MjData) -> None:
        """Appends one video frame."""
        self.renderer.frame(data)
        self.frames += 1

    def end_step(self, record: StepRecord, data: mujoco.MjData) -> None:
        """Writes the settled step as a key frame, captioned with the mirror's verdict."""
        if self.key_frames is None:
            return
        verdict = "mirror agreed" if record.consistent else f"mirror disagreed on {len(record.mismatches)} fluents"
        self.renderer.drawing(self.panel.recaption(f"{self._caption} ({verdict})"))
        self.renderer.key_frame(data, self.key_frames / f"step_{record.step:03d}.png")

    def close(self) -> None:
        """Waits for the frames still being rendered and finishes the video file."""
        self.renderer.close()

    def abort(self) -> None:
        """Stops rendering at once, leaving the video unfinished (a run that failed or was interrupted)."""
        self.renderer.abort()
