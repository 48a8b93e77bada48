"""A video frame of a state: the 3D views from the left, a drawing of the symbolic state on the right."""

from __future__ import annotations

import copy
from typing import Sequence

import mujoco
import numpy as np

from tamp_mj.render.view import SceneView, pixels

MOVING_VIEW_SHRINK = 2
"""The views after the first (the hand camera) move with the arm, so none of their pixels can be
rendered once and reused: they are rendered at half the width and height without multisampling and
shown doubled: 2.7 ms a frame for the Jaco's hand view (instance 1, with its floor bounded and its
cylinders in two stacks, tamp_mj/render/view.py) instead of 86 to 190 ms at 640 x 480 multisampled."""


def check_frame_size(width: int, height: int) -> None:
    """Raises ValueError unless a view of width x height can be encoded and shrunk for the moving views."""
    if width % 4 or height % 4:
        raise ValueError(f"video frames need sizes that are multiples of 4 (H.264, and the moving views at half size), got {width} x {height}")


class Compositor:
    """Composes frames of `model`'s states seen by `cameras`, each view width x height, beside a drawing of that size."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int, cameras: Sequence[str]) -> None:
        check_frame_size(width, height)
        plain = copy.deepcopy(model)
        plain.vis.quality.offsamples = 0
        shrunk = (width // MOVING_VIEW_SHRINK, height // MOVING_VIEW_SHRINK)
        self.views = [SceneView(model, width, height, cameras[0])]
        self.views += [SceneView(plain, *shrunk, camera) for camera in cameras[1:]]
        self.width, self.height = width, height
        self._shrunk = np.empty((shrunk[1], shrunk[0], 3), dtype=np.uint8)

    def compose(self, data: mujoco.MjData, drawing: np.ndarray) -> np.ndarray:
        """A new frame of `data`'s state beside `drawing` (height x width x 3)."""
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
        frame[:, len(self.views) * width :] = drawing
        return frame

    def close(self) -> None:
        """Releases the views' OpenGL resources."""
        for view in self.views:
            view.close()
