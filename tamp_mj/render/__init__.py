"""Off-screen renders of an execution: an MP4 of the 3D view beside a top-down drawing of the symbolic state, and PNG key frames."""

from __future__ import annotations

import importlib

_HOMES = {
    "SceneView": "tamp_mj.render.view",
    "StatePanel": "tamp_mj.render.panel",
    "draw_state": "tamp_mj.render.panel",
    "VideoRecorder": "tamp_mj.render.video",
}
"""The module each name is defined in, imported at first use: the renderer process needs neither matplotlib nor the scene."""

__all__ = sorted(_HOMES)


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module 'tamp_mj.render' has no attribute {name!r}")
    return getattr(importlib.import_module(_HOMES[name]), name)
