"""Where a state puts everything a view draws: the fields of MjData that rendering reads, as one buffer of bytes.

The renderer process draws states it never simulated. It receives, per frame, what `mjv_updateScene`
reads of a state: the placed bodies, geoms, sites, cameras, lights, tendon paths and flex vertices,
with the joint positions, controls and activations that decorations may show. They are copied as
they are, not recomputed from the joint positions: after `mj_step` they describe the state before
its last integration, and a frame recomputed from `qpos` would be one physics step off the frame
that rendering the simulated data itself gives.
"""

from __future__ import annotations

import mujoco
import numpy as np

FIELDS = (
    "qpos", "mocap_pos", "mocap_quat", "act", "ctrl", "time",
    "xpos", "xquat", "xmat", "xipos", "ximat", "xanchor", "xaxis", "subtree_com",
    "geom_xpos", "geom_xmat", "site_xpos", "site_xmat", "cam_xpos", "cam_xmat", "light_xpos", "light_xdir",
    "ten_wrapadr", "ten_wrapnum", "ten_length", "wrap_obj", "wrap_xpos", "flexvert_xpos",
)
"""The MjData fields a view of the state reads."""


class Placements:
    """Packs the rendered fields of a model's MjData into bytes, and unpacks such bytes into another MjData of that model."""

    def __init__(self, model: mujoco.MjModel) -> None:
        sample = mujoco.MjData(model)
        self.fields = [name for name in FIELDS if np.asarray(getattr(sample, name)).size]
        self._buffer = bytearray(sum(np.asarray(getattr(sample, name)).nbytes for name in self.fields))
        self._views = _views(sample, self.fields, self._buffer)

    @property
    def size(self) -> int:
        """Bytes of one packed state."""
        return len(self._buffer)

    def pack(self, data: mujoco.MjData) -> bytes:
        """The rendered fields of `data`, as bytes."""
        for name, view in zip(self.fields, self._views):
            np.copyto(view, getattr(data, name))
        return bytes(self._buffer)

    def unpack(self, packed: bytes | bytearray | memoryview, data: mujoco.MjData) -> None:
        """Writes packed fields into `data`."""
        if len(packed) != self.size:
            raise ValueError(f"a packed state of this model is {self.size} bytes, got {len(packed)}")
        for name, view in zip(self.fields, _views(data, self.fields, packed)):
            target = getattr(data, name)
            if isinstance(target, np.ndarray):
                target[...] = view
            else:
                setattr(data, name, float(view))


def _views(data: mujoco.MjData, fields: list[str], buffer: bytes | bytearray | memoryview) -> list[np.ndarray]:
    """One array per field, laid end to end over `buffer`, shaped and typed as the field is in `data`."""
    views, offset = [], 0
    for name in fields:
        field = np.asarray(getattr(data, name))
        views.append(np.frombuffer(buffer, dtype=field.dtype, count=field.size, offset=offset).reshape(field.shape))
        offset += field.nbytes
    return views
