"""Each RDDL primitive as the Jaco's trajectory: Cartesian waypoints of the pinch site, IK per waypoint, checked before sending."""

from __future__ import annotations

import copy
import time
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from tamp_mj.abstraction import POSITION_TOLERANCE
from tamp_mj.arms.base import Primitive, Refusal, Segment
from tamp_mj.arms.jaco_layout import CARRY, GRASP_HEIGHT, RAISE, carriage_y, held_reach, pinch_target, rail_offset
from tamp_mj.arms.limits import JACO_CLEARANCE, JACO_REACH_FAR, JACO_REACH_NEAR
from tamp_mj.layout import CAN_HEIGHT, can_position
from tamp_mj.symbolic_state import SymbolicState

if TYPE_CHECKING:
    from tamp_mj.arms.jaco import JacoRig

STEP = 0.01
"""Metres between two Cartesian waypoints of the pinch site."""

LIFT_STEP = 0.02
"""Metres between two checked poses of a change-shelf's lift motion."""

FINGER_SLACK = 0.0015
"""Metres of air between the fingers and the can they come down around or let go of: the fingers
open only this far, so that they reach as little as they can into the footprints beside the can."""

SIDE_CLEAR = 0.22
"""Metres past the rack's side edge to which the hand moves before the lift changes shelf: the elbow,
up to 0.12 m to the -x side of the hand in the safe position, is then beside the boards, not over them."""

SEEN_LIMIT = 0.5 * POSITION_TOLERANCE
"""RDDL units (0.05): the largest offset of a can from its predicted place that the hand corrects by what it sees.
Closing pushes a can about 0.85 mm (0.017 units at 5 cm) towards the carriage and opening gives some of it
back; aiming each grasp at the can as it stands and each put-down by where it sits in the hand keeps
those pushes from adding up over regrasps (docs/physics.md). Half of the mirror's POSITION_TOLERANCE: a
can further off was moved by something other than the hand (a bump, a slip), and the hand then works
at the predicted place, so the mirror keeps showing the fault rather than the arm tidying it away."""

FLUENT_OF = {"move": "x_position_a", "extend": "y_position_a", "retract": "y_position_a"}


def plan_motion(rig: "JacoRig", primitive: Primitive, before: SymbolicState, after: SymbolicState, ctrl: np.ndarray,
                data: mujoco.MjData) -> list[Segment] | Refusal:
    """The primitive's segments, or the Refusal of its first waypoint that fails a check; `data` is what the arm sees."""
    return _Planner(rig, before, ctrl, data).plan(primitive, after)


class _Planner:
    """Builds one step's segments from the arm's current set-points, each waypoint solved and checked."""

    def __init__(self, rig: "JacoRig", before: SymbolicState, ctrl: np.ndarray, data: mujoco.MjData) -> None:
        from tamp_mj.arms.jaco import ARM_JOINTS, GRIP_CLOSED, GRIP_OPEN

        self.rig, self.layout, self.before, self.data = rig, rig.layout, before, data
        self.open, self.closed = np.full(3, GRIP_OPEN), np.full(3, GRIP_CLOSED)
        self.joint_act = [rig.act[j] for j in ARM_JOINTS]
        self.joints = ctrl[self.joint_act].copy()
        self.rail, self.lift = (float(ctrl[rig.act[n]]) for n in ("rail", "lift"))
        self.grip = ctrl[rig.finger_act].copy()
        self.ctrl = ctrl.copy()
        self.held = before.held_can
        self.ignored: str | None = None
        self.checker = rig.clearance

    def plan(self, primitive: Primitive, after: SymbolicState) -> list[Segment] | Refusal:
        kind, can, before = primitive.kind, primitive.can, self.before
        try:
            if kind == "hold":
                return [self._still("y_position_a")]
            if kind == "close-on-air":
                return [self._still(f"holding({can})", grip=self.closed), self._still(f"holding({can})", grip=self.open)]
            if kind == "change-shelf":
                return self._change_shelf(after.working_shelf)
            if kind in ("move", "extend", "retract"):
                height = GRASP_HEIGHT + (RAISE if before.held_can is None else CARRY)
                reach = held_reach(self.layout, before)
                start = pinch_target(self.layout, before, height, reach)
                end = pinch_target(self.layout, after, height, reach)
                corner = np.array([end[0], start[1], start[2]])
                segments = [self._line(corner, FLUENT_OF[kind])] if abs(corner[0] - start[0]) > 1e-9 else []
                return segments + [self._line(end, "y_position_a")]
            if kind == "pick-up":
                return self._pick_up(can, after)
            if kind == "put-down":
                return self._put_down(can, after)
        except _Refused as refused:
            return refused.refusal
        raise ValueError(f"the Jaco has no motion for {kind!r}")

    def _change_shelf(self, shelf: str) -> list[Segment]:
        """On the lift in the safe position; where that brings the arm too near a board (an elbow over the
        shelves when the safe position is close to them), beside the rack instead: the hand first moves
        along the front to SIDE_CLEAR past the rack's side, rides the lift there, and comes back."""
        fluent = f"working-shelf({shelf})"
        lift = self.lift
        try:
            return [self._lift(shelf)]
        except _Refused:
            self.lift = lift
        start = self._pinch()
        aside = start.copy()
        aside[0] = 0.5 * self.layout.shelf_width + SIDE_CLEAR
        back = start.copy()
        back[2] += self.layout.board_tops[shelf] - self.layout.board_tops[self.before.working_shelf]
        return [self._line(aside, fluent), self._lift(shelf), self._line(back, fluent)]

    def _pick_up(self, can: str, after: SymbolicState) -> list[Segment]:
        """Over the can (where it is seen) with the hand raised and open, down around it, close, lift, and
        centre it on the arm."""
        layout, before = self.layout, self.before
        fluent = f"holding({can})"
        self.ignored = can
        centre = can_position(layout, can, before)
        centre[:2] += self._seen_offset(can, centre)
        board = layout.board_tops[before.working_shelf]
        over = np.array([centre[0], centre[1], board + GRASP_HEIGHT + RAISE])
        down = over.copy()
        down[2] = board + GRASP_HEIGHT
        around, closed = self.checker.finger_angles(self.rail, self.lift, self.joints, can)
        segments = [self._line(over, fluent), self._still(fluent, grip=around), self._line(down, fluent),
                    self._still(fluent, grip=closed, grasp=can)]
        self.held = can
        reach = held_reach(layout, after)
        lifted = down.copy()
        lifted[2] += CARRY
        centred = pinch_target(layout, after, GRASP_HEIGHT + CARRY, reach)
        segments += [self._line(lifted, fluent), self._line(centred, fluent, memory=(reach,))]
        return segments

    def _put_down(self, can: str, after: SymbolicState) -> list[Segment]:
        """The can lowered onto the board and let go; the hand opened, raised off it and back over the tip."""
        layout = self.layout
        fluent = f"on-shelf({can}, {after.working_shelf})"
        self.ignored = can
        start = pinch_target(layout, self.before, GRASP_HEIGHT + CARRY, held_reach(layout, self.before))
        down = start.copy()
        down[2] -= CARRY
        # The held can is off its predicted place by what closing pushed it (and the servos' error): the hand
        # sets it down that much the other way, so that it lands where the domain puts it.
        down[:2] -= self._seen_offset(can, can_position(layout, can, self.before))
        segments = [self._line(down, fluent)]
        self.held = None
        around, _ = self.checker.finger_angles(self.rail, self.lift, self.joints, can)
        segments.append(self._still(fluent, grip=around, release=can))
        raised = down.copy()
        raised[2] += RAISE
        tip = pinch_target(layout, after, GRASP_HEIGHT + RAISE)
        segments += [self._line(raised, fluent), self._line(tip, fluent, memory=(0.0,)), self._still(fluent, grip=self.open)]
        return segments

    def _seen_offset(self, can: str, predicted: np.ndarray) -> np.ndarray:
        """Metres (x, y) that `can` stands off its `predicted` centre in physics; zero beyond SEEN_LIMIT."""
        offset = self.data.xpos[self.rig.can_bodies[can], :2] - predicted[:2]
        if np.max(np.abs(offset)) > SEEN_LIMIT * self.layout.scale:
            return np.zeros(2)
        return offset

    # -- segments ------------------------------------------------------------------------

    def _still(self, fluent: str, grip: np.ndarray | None = None, release: str | None = None, grasp: str | None = None) -> Segment:
        """The fingers to `grip` where the arm is, checked there."""
        if grip is not None:
            self.grip = grip
            self._check(fluent)
        return Segment(self._row()[None, :], release=release, grasp=grasp)

    def _lift(self, shelf: str) -> Segment:
        """The lift to `shelf`'s board, the arm's posture unchanged; every LIFT_STEP of the way checked."""
        goal = float(self.layout.board_tops[shelf])
        count = max(1, int(np.ceil(abs(goal - self.lift) / LIFT_STEP)))
        start, rows = self.lift, []
        for i in range(1, count + 1):
            self.lift = start + (goal - start) * i / count
            self._check(f"working-shelf({shelf})")
            rows.append(self._row())
        return Segment(np.array(rows))

    def _line(self, goal: np.ndarray, fluent: str, memory: tuple[float, ...] | None = None) -> Segment:
        """The pinch site along a straight line to `goal`, a waypoint every STEP, each solved and checked."""
        start = self._pinch()
        count = max(1, int(np.ceil(np.linalg.norm(goal - start) / STEP)))
        rows = []
        for i in range(1, count + 1):
            target = start + (goal - start) * i / count
            rail = float(target[0] + rail_offset(self.layout, float(target[1])))
            solved = self.rig.ik.solve(target, rail, self.lift, self.joints)
            if solved is None:
                raise _Refused(Refusal("IK failed" if self._reachable(target) else "unreachable", fluent))
            self.joints, self.rail = solved, rail
            self._check(fluent)
            rows.append(self._row())
        return Segment(np.array(rows), memory=memory)

    def _pinch(self) -> np.ndarray:
        """Where the current set-points put the pinch site."""
        return self.checker.pinch(self.rail, self.lift, self.joints)

    def _reachable(self, target: np.ndarray) -> bool:
        ahead = target[1] - carriage_y(self.layout)
        return JACO_REACH_NEAR - 1e-9 <= ahead <= JACO_REACH_FAR + 1e-9

    def _check(self, fluent: str) -> None:
        """Refuses the step if the arm at the current set-points, or the held can, comes within JACO_CLEARANCE of an obstacle."""
        hit = self.checker.obstacle(self.rail, self.lift, self.joints, self.grip, self.before, self.held, self.ignored)
        if hit is not None:
            raise _Refused(Refusal(f"collision with {hit}", fluent))

    def _row(self) -> np.ndarray:
        row = self.ctrl.copy()
        row[self.joint_act] = self.joints
        row[self.rig.act["rail"]], row[self.rig.act["lift"]], row[self.rig.finger_act] = self.rail, self.lift, self.grip
        return row


class _Refused(Exception):
    def __init__(self, refusal: Refusal) -> None:
        self.refusal = refusal


class Clearance:
    """A copy of the scene in which every robot geom and the held can carry JACO_CLEARANCE as a contact margin:
    a pose is checked by placing the arm and the cans in it and running MuJoCo's collision detection."""

    def __init__(self, rig: "JacoRig") -> None:
        from tamp_mj.arms.jaco import FINGERS, PREFIX

        model = copy.deepcopy(rig.model)
        self.rig, self.model, self.data = rig, model, mujoco.MjData(model)
        self.robot = {g for g in range(model.ngeom) if (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "").startswith(PREFIX) and model.geom_contype[g]}
        model.geom_margin[list(self.robot)] = JACO_CLEARANCE
        problem = rig.layout.problem
        self.can_geom = {c: model.geom(f"can_{c}").id for c in problem.cans}
        self.can_qpos = {c: int(model.jnt_qposadr[model.joint(f"can_{c}").id]) for c in problem.cans}
        self.board = {model.geom(f"board_{s}").id: s for s in problem.shelves}
        posts = {g: f"post {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g)[5:]}" for g in range(model.ngeom)
                 if (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "").startswith("post_")}
        self.names = {g: f"can {c}" for c, g in self.can_geom.items()} | {g: f"board {s}" for g, s in self.board.items()} | posts
        self.arm_qpos = rig.arm_qpos
        self.fingers = [int(model.jnt_qposadr[model.joint(f"{PREFIX}hand/{f}").id]) for f in FINGERS]
        self.openings: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self.checks, self.seconds = 0, 0.0
        """Poses checked and their wall seconds: the benchmark's cost of the clearance check."""

    def finger_angles(self, rail: float, lift: float, joints: np.ndarray, can: str) -> tuple[np.ndarray, np.ndarray]:
        """Each finger's angle (rad) around `can` (FINGER_SLACK off it) and closed on it (SQUEEZE past touching),
        with the can centred between the fingers; the same for every can of one radius."""
        from tamp_mj.arms.jaco import GRIP_CLOSED, SQUEEZE

        radius = round(float(self.rig.layout.can_radii[can]), 9)
        if radius not in self.openings:
            self._place(rail, lift, joints)
            address = self.can_qpos[can]
            centre = self.data.site_xpos[self.rig.pinch] - [0.0, 0.0, GRASP_HEIGHT - 0.5 * CAN_HEIGHT]
            self.data.qpos[address : address + 7] = [*centre, 1, 0, 0, 0]
            around = np.array([self._angle(k, can, FINGER_SLACK) for k in range(3)])
            touch = np.array([self._angle(k, can, 0.0) for k in range(3)])
            self.openings[radius] = (around, np.minimum(touch + SQUEEZE, GRIP_CLOSED))
        around, closed = self.openings[radius]
        return around.copy(), closed.copy()

    def _angle(self, finger: int, can: str, gap: float) -> float:
        """By bisection: the largest angle of one finger (the others open) that keeps it `gap` off the can."""
        from tamp_mj.arms.jaco import GRIP_CLOSED, GRIP_OPEN

        model, data, geom = self.model, self.data, self.can_geom[can]
        data.qpos[self.fingers] = GRIP_OPEN
        free, touching = GRIP_OPEN, GRIP_CLOSED
        for _ in range(14):
            middle = 0.5 * (free + touching)
            data.qpos[self.fingers[finger]] = middle
            mujoco.mj_kinematics(model, data)
            distance = min(mujoco.mj_geomDistance(model, data, g, geom, 0.05, None) for g in self.rig.finger_geoms[finger])
            free, touching = (middle, touching) if distance > gap else (free, middle)
        return free

    def _place(self, rail: float, lift: float, joints: np.ndarray, grip: np.ndarray | None = None) -> None:
        data = self.data
        data.qpos[self.rig.rail], data.qpos[self.rig.lift], data.qpos[self.arm_qpos] = rail, lift, joints
        if grip is not None:
            data.qpos[self.fingers] = grip
        mujoco.mj_kinematics(self.model, data)

    def pinch(self, rail: float, lift: float, joints: np.ndarray) -> np.ndarray:
        """The pinch site's position at these joints."""
        self._place(rail, lift, joints)
        return self.data.site_xpos[self.rig.pinch].copy()

    def obstacle(self, rail: float, lift: float, joints: np.ndarray, grip: np.ndarray, state: SymbolicState,
                 held: str | None, ignored: str | None) -> str | None:
        """'board s2' or 'can c1' if the arm or the held can comes within JACO_CLEARANCE of it, else None."""
        started = time.perf_counter()
        try:
            return self._obstacle(rail, lift, joints, grip, state, held, ignored)
        finally:
            self.checks += 1
            self.seconds += time.perf_counter() - started

    def _obstacle(self, rail: float, lift: float, joints: np.ndarray, grip: np.ndarray, state: SymbolicState,
                  held: str | None, ignored: str | None) -> str | None:
        model, data, layout = self.model, self.data, self.rig.layout
        self._place(rail, lift, joints, grip)
        for can, address in self.can_qpos.items():
            if can == held:
                centre = data.site_xpos[self.rig.pinch] - np.array([0.0, 0.0, GRASP_HEIGHT - 0.5 * CAN_HEIGHT])
            else:
                centre = can_position(layout, can, state) if state.cans[can].shelf is not None else np.array([0, 0, -5.0])
            data.qpos[address : address + 7] = [*centre, 1, 0, 0, 0]
        if held is not None:
            model.geom_margin[self.can_geom[held]] = JACO_CLEARANCE
        mujoco.mj_kinematics(model, data)
        mujoco.mj_collision(model, data)
        if held is not None:
            model.geom_margin[self.can_geom[held]] = 0.0
        held_geom = self.can_geom.get(held) if held is not None else None
        for a, b in data.contact.geom[: data.ncon]:
            for mover, other in ((int(a), int(b)), (int(b), int(a))):
                if mover not in self.robot and mover != held_geom:
                    continue
                if other in self.robot or other == held_geom or other not in self.names:
                    continue
                if ignored is not None and other == self.can_geom[ignored]:
                    continue
                if mover == held_geom and self.board.get(other) == state.working_shelf:
                    continue
                return self.names[other]
        return None
