"""Off-screen renders of an execution: an MP4 of the 3D view beside a top-down drawing of the symbolic state, and PNG key frames."""

from __future__ import annotations

import os
from pathlib import Path

# EGL renders without a display; a user's own choice (glfw, osmesa) wins.
os.environ.setdefault("MUJOCO_GL", "egl")

import imageio.v2 as imageio  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from tamp_mj.executor import StepRecord  # noqa: E402
from tamp_mj.problem import Problem  # noqa: E402
from tamp_mj.scene import Scene  # noqa: E402
from tamp_mj.symbolic_state import SymbolicState  # noqa: E402

SHELF_COLOUR = "#8b5a2b"
CAN_COLOUR = "#cc2418"
ARM_COLOUR = "black"


def draw_state(problem: Problem, state: SymbolicState, caption: str, width: int, height: int) -> np.ndarray:
    """The symbolic state seen from above, one panel per shelf as in the paper's figures, as an RGB image."""
    figure = Figure(figsize=(width / 100, height / 100), dpi=100)
    canvas = FigureCanvasAgg(figure)
    bounds = problem.bounds
    # Below the front edge there is room for the arm in the safe position.
    low_y = problem.safe_y - 1.0
    axes = figure.subplots(1, len(problem.shelves), squeeze=False)[0]
    for ax, shelf in zip(axes, problem.shelves):
        ax.add_patch(Rectangle((bounds.x0, bounds.y0), bounds.x1 - bounds.x0, bounds.y1 - bounds.y0, color=SHELF_COLOUR))
        for can in state.cans_on(shelf):
            _draw_can(ax, problem, state, can, hatch=None)
        if shelf == state.working_shelf:
            ax.add_patch(Rectangle((state.arm_x, low_y), problem.arm_width, state.arm_y - low_y, color=ARM_COLOUR))
            if state.held_can is not None:
                _draw_can(ax, problem, state, state.held_can, hatch="///")
        ax.set_xlim(bounds.x0, bounds.x1)
        ax.set_ylim(low_y, bounds.y1)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(shelf + (" (working)" if shelf == state.working_shelf else ""), fontsize=8)
    figure.suptitle(caption, fontsize=8)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def _draw_can(ax, problem: Problem, state: SymbolicState, can: str, hatch: str | None) -> None:
    size_x, size_y = problem.can_sizes[can]
    place = state.cans[can]
    ax.add_patch(Rectangle((place.x, place.y), size_x, size_y, facecolor=CAN_COLOUR, edgecolor="black", hatch=hatch, lw=0.5))
    ax.text(place.x + 0.5 * size_x, place.y + 0.5 * size_y, can, ha="center", va="center", fontsize=5, color="white")


class VideoRecorder:
    """An executor observer that writes the 3D view beside the symbolic drawing to an MP4, and a PNG per step."""

    def __init__(
        self,
        scene: Scene,
        video: str | Path,
        key_frames: str | Path | None = None,
        fps: float = 30.0,
        width: int = 640,
        height: int = 480,
        camera: str = "front_three_quarter",
    ) -> None:
        if width % 2 or height % 2:
            raise ValueError(f"video frames need even sizes for H.264, got {width} x {height}")
        self.scene = scene
        self.frame_period = 1.0 / fps
        self.width, self.height, self.camera = width, height, camera
        self.video = Path(video)
        self.video.parent.mkdir(parents=True, exist_ok=True)
        self.key_frames = Path(key_frames) if key_frames is not None else None
        if self.key_frames is not None:
            self.key_frames.mkdir(parents=True, exist_ok=True)
        self.renderer = mujoco.Renderer(scene.model, height, width)
        # Shadows and reflections cost most of a CPU frame and show nothing the mirror checks.
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self.writer = imageio.get_writer(self.video, fps=fps, codec="libx264", macro_block_size=2, ffmpeg_log_level="error")
        self.frames = 0
        self._panel = draw_state(scene.problem, scene.problem.initial, "start", width, height)
        self._predicted = scene.problem.initial
        self._caption = ""

    def begin_step(self, step: int, action: str, predicted: SymbolicState) -> None:
        """Draws the state the step should reach, captioned with the action."""
        self._predicted = predicted
        self._caption = f"step {step}: {action}"
        self._panel = draw_state(self.scene.problem, predicted, self._caption, self.width, self.height)

    def frame(self, data: mujoco.MjData) -> None:
        """Appends one video frame."""
        self.writer.append_data(self._compose(data))
        self.frames += 1

    def end_step(self, record: StepRecord, data: mujoco.MjData) -> None:
        """Writes the settled step as a key frame, captioned with the mirror's verdict."""
        if self.key_frames is None:
            return
        verdict = "mirror agreed" if record.consistent else f"mirror disagreed on {len(record.mismatches)} fluents"
        self._panel = draw_state(self.scene.problem, self._predicted, f"{self._caption} ({verdict})", self.width, self.height)
        imageio.imwrite(self.key_frames / f"step_{record.step:03d}.png", self._compose(data))

    def close(self) -> None:
        """Finishes the video file."""
        self.writer.close()
        self.renderer.close()

    def _compose(self, data: mujoco.MjData) -> np.ndarray:
        self.renderer.update_scene(data, camera=self.camera)
        return np.concatenate([self.renderer.render(), self._panel], axis=1)
