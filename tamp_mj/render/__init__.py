"""Off-screen renders of an execution: an MP4 of the 3D view beside a top-down drawing of the symbolic state, and PNG key frames."""

from __future__ import annotations

from tamp_mj.render.panel import StatePanel, draw_state
from tamp_mj.render.video import VideoRecorder
from tamp_mj.render.view import SceneView

__all__ = ["SceneView", "StatePanel", "VideoRecorder", "draw_state"]
