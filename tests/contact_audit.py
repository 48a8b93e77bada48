"""An executor observer that records every contact a legal plan must never make in physics."""

from __future__ import annotations

import re

import mujoco

from tamp_mj.executor import CONTROL_PERIOD
from tamp_mj.scene import Scene
from tamp_mj.symbolic_state import SymbolicState


class ContactAudit:
    """Watches every control tick: the robot may touch only the can it grasps or holds, a can only its board.

    `violations` lists (step, action, geom, geom) for every other contact: the boom against anything,
    a pad against a board, a post or another can, two cans, a can against the frame or the floor."""

    frame_period = 0.5 * CONTROL_PERIOD  # below the tick, so that every tick is seen

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        model = scene.model
        self.names = {i: mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, i) or "" for i in range(model.ngeom)}
        self.can_of = {geom: can for can, geom in scene.can_geoms.items()}
        self.boards = set(scene.board_geoms.values())
        self.pads = set(scene.pad_geoms)
        self.violations: list[tuple[int, str, str, str]] = []
        self._step, self._action, self._allowed = -1, "start", set()
        self._held: str | None = None

    def begin_step(self, step: int, action: str, predicted: SymbolicState) -> None:
        self._step, self._action = step, action
        named = re.findall(r"(?:pick-up|put-down)\((\w+)\)", action)
        self._allowed = {c for c in (self._held, predicted.held_can, *named) if c is not None}
        self._held = predicted.held_can

    def frame(self, data: mujoco.MjData) -> None:
        for a, b in data.contact.geom[: data.ncon]:
            a, b = int(a), int(b)
            if not self._allowed_pair(a, b):
                entry = (self._step, self._action, *sorted((self.names[a], self.names[b])))
                if entry not in self.violations:
                    self.violations.append(entry)

    def end_step(self, record, data: mujoco.MjData) -> None:
        pass

    def _allowed_pair(self, a: int, b: int) -> bool:
        for one, other in ((a, b), (b, a)):
            if one in self.can_of and other in self.boards:
                return True
            if one in self.pads and other in self.can_of:
                return self.can_of[other] in self._allowed
        return False
