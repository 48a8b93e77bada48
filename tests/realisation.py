"""A plan realised in physics: every step agreeing, the goal reached, and no contact a legal plan must never make."""

from __future__ import annotations

import re
from typing import Sequence

import mujoco
import numpy as np

from tamp_mj.actions import Action
from tamp_mj.executor import CONTROL_PERIOD, Executor
from tamp_mj.layout import CAN_HEIGHT
from tamp_mj.planners.reference import reference_plan
from tamp_mj.problem import Problem
from tamp_mj.scene import Scene, build_scene
from tamp_mj.symbolic_state import SymbolicState


class ContactAudit:
    """Watches every control tick for what a legal plan must never do in physics.

    `violations` lists (step, action, what, what) for every contact but a can on its board and a pad on
    the can it grasps or holds (the boom against anything, a pad against a board, a post or another
    can, two cans, a can against the frame or the floor), and for every tick at which a pad at a can's
    height over the shelves reaches outside the RDDL footprint of the can it grasps or holds."""

    frame_period = 0.5 * CONTROL_PERIOD  # below the tick, so that every tick is seen

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        model = scene.model
        self.names = {i: mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, i) or "" for i in range(model.ngeom)}
        self.can_of = {geom: can for can, geom in scene.can_geoms.items()}
        self.boards = set(scene.board_geoms.values())
        self.pads = set(scene.rig.grip_geoms)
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
                self._record(*sorted((self.names[a], self.names[b])))
        for pad in self.pads:
            if self._among_cans(data, pad) and not any(self._inside_footprint(data, pad, c) for c in self._allowed):
                self._record(self.names[pad], "outside every footprint it may enter")

    def end_step(self, record, data: mujoco.MjData) -> None:
        pass

    def _record(self, what: str, other: str) -> None:
        entry = (self._step, self._action, what, other)
        if entry not in self.violations:
            self.violations.append(entry)

    def _allowed_pair(self, a: int, b: int) -> bool:
        for one, other in ((a, b), (b, a)):
            if one in self.can_of and other in self.boards:
                return True
            if one in self.pads and other in self.can_of:
                return self.can_of[other] in self._allowed
        return False

    def _box(self, data: mujoco.MjData, geom: int) -> tuple[np.ndarray, np.ndarray]:
        """A pad's world bounds; pads only slide, so their boxes stay axis-aligned."""
        centre, half = data.geom_xpos[geom], self.scene.model.geom_size[geom]
        return centre - half, centre + half

    def _among_cans(self, data: mujoco.MjData, pad: int) -> bool:
        """Whether a pad is over the shelves at the height of a shelf's cans."""
        low, high = self._box(data, pad)
        layout = self.scene.layout
        over = high[1] > 0.0 and low[1] < layout.shelf_depth
        return over and any(low[2] < top + CAN_HEIGHT and high[2] > top for top in layout.board_tops.values())

    def _inside_footprint(self, data: mujoco.MjData, pad: int, can: str) -> bool:
        low, high = self._box(data, pad)
        centre = data.xpos[self.scene.can_bodies[can]]
        half = 0.5 * np.array(self.scene.problem.can_sizes[can]) * self.scene.layout.scale
        return bool(np.all(low[:2] >= centre[:2] - half) and np.all(high[:2] <= centre[:2] + half))


def assert_realised(problem: Problem, plan: Sequence[Action] | None = None) -> Executor:
    """Executes `plan` (default: the reference plan) and asserts that physics realised it; returns the executor."""
    plan = reference_plan(problem) if plan is None else plan
    scene = build_scene(problem)
    audit = ContactAudit(scene)
    executor = _assert_every_step_mirrored(Executor(problem, scene=scene, observer=audit), plan)
    assert not audit.violations, audit.violations[:5]
    assert len(executor.records) == len(plan)
    return executor


def assert_mirrored(problem: Problem, plan: Sequence[Action] | None = None, arm: str = "jaco") -> Executor:
    """Executes `plan` (default: the reference plan) with `arm` and asserts every step applied, consistent and
    settled, and the goal reached, predicted and in physics; returns the executor."""
    plan = reference_plan(problem) if plan is None else plan
    return _assert_every_step_mirrored(Executor(problem, arm=arm), plan)


def _assert_every_step_mirrored(executor: Executor, plan: Sequence[Action]) -> Executor:
    """Executes `plan` and asserts every step applied, consistent and settled, and the goal reached, predicted
    and in physics."""
    for action in plan:
        record = executor.step(action)
        assert record.outcome == "applied", f"step {record.step} {record.action}: {record.outcome}"
        assert record.consistent, [str(m) for m in record.mismatches]
        assert record.settled, f"step {record.step} {record.action} did not settle"
    assert record.goal_reached and executor.read_state().goal_reached()
    return executor
