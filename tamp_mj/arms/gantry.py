"""The Cartesian gantry (gantry.xml): slide joints whose targets are the RDDL arm's coordinates times the scale."""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields, replace
from pathlib import Path
from typing import Sequence

import mujoco
import numpy as np

from tamp_mj.arms.base import ArmPose, Primitive, Refusal, Segment
from tamp_mj.arms.gantry_layout import (
    BOOM_FILL,
    BOOM_HEIGHT,
    GRIP_CLEARANCE,
    GRIP_SQUEEZE,
    PAD_BOTTOM,
    PAD_RISE,
    PAD_THICKNESS,
    PAD_TOP,
    make_layout,
    pad_length,
)
from tamp_mj.layout import CAN_HEIGHT, LIFT, POST_SIZE, Layout
from tamp_mj.problem import Problem
from tamp_mj.symbolic_state import SymbolicState

MODEL = Path(__file__).with_suffix(".xml")

PREFIX = "gantry/"
"""The prefix of every name the gantry brings into a scene."""

COLUMN_SETBACK = 0.2
"""The gantry's column stands this far (m) behind the safe position, clear of a held can."""

PALM_THICKNESS = 0.007
"""The palm's height (m): a visual bar on the pads' tops, above a grasped can."""

JOINT_MARGIN = 0.005
"""Slack (m) added to each joint range, so that no target at the edge of the shelves hits a limit."""

SPEEDS = {"x": 0.25, "y": 0.25, "z": 0.15, "reach": 0.1, "grip": 0.05, "shift": 0.1, "lower": 0.1}
"""Mean speed (m/s) of each set-point along a motion; slow enough that the position servos track the
path within a few millimetres, so physics sweeps the path the domain checks, and fast enough to run."""

ACTUATOR_OF = {"x": "arm_x", "y": "arm_y", "z": "arm_z", "reach": "reach", "grip": "grip", "shift": "shift", "lower": "lower"}
SERVO_JOINTS = {"x": "arm_x", "y": "arm_y", "z": "arm_z", "reach": "reach", "shift": "shift", "lower": "lower"}
JOINTS = ("arm_x", "arm_y", "arm_z", "reach", "shift", "lower", "pad_left", "pad_right")

SETTLE_POSITION = 0.001
"""Metres within which every servoed joint must be at its target for a motion to count as finished: a
carried can's weight, not gravity-compensated, holds the z servo some 0.6 mm below its set-point."""

SETTLE_SPEED = 0.005
"""m/s under which every joint must move for a motion to count as finished."""


@dataclass(frozen=True)
class JointTargets:
    """Set-points of the arm's actuators, in world metres: boom centre x, tip y, board height z, the
    hand's reach ahead of the tip, grip opening, the hand's shift off the centre line and how far it is lowered."""

    x: float
    y: float
    z: float
    reach: float
    grip: float
    shift: float = 0.0
    lower: float = 0.0

    def with_(self, **changes: float) -> "JointTargets":
        """A copy with some targets changed."""
        return replace(self, **changes)


AXES = tuple(f.name for f in fields(JointTargets))


def arm_targets(layout: Layout, state: SymbolicState) -> JointTargets:
    """The actuator targets that realise the arm's part of `state`: a free hand raised and closed, or
    lowered onto the held can, which rides LIFT above the board centred on the arm."""
    problem = layout.problem
    x = layout.world_x(state.arm_x + 0.5 * problem.arm_width)
    y = layout.world_y(state.arm_y)
    z = layout.board_tops[state.working_shelf]
    if state.held_can is None:
        return JointTargets(x, y, z, 0.0, 0.0)
    can = state.held_can
    reach = grasp_reach(layout, state.cans[can].y - state.arm_y, can)
    return JointTargets(x, y, z + LIFT, reach, layout.can_radii[can] - GRIP_SQUEEZE, shift=0.0, lower=PAD_RISE)


def grasp_reach(layout: Layout, depth: float, can: str) -> float:
    """The reach (m) that centres the pads on a can whose front is `depth` RDDL units ahead of the tip."""
    size_y = layout.problem.can_sizes[can][1]
    # At zero reach the pads end at the tip; their middle is half a pad behind it.
    return (depth + 0.5 * size_y) * layout.scale + 0.5 * pad_length(layout)


def open_grip(layout: Layout, can: str) -> float:
    """The pad opening (m) that clears `can` by GRIP_CLEARANCE and stays inside its footprint (see gantry_layout.PAD_ROOM)."""
    return layout.can_radii[can] + GRIP_CLEARANCE


def grasp_shift(layout: Layout, state: SymbolicState, can: str) -> float:
    """The hand's shift (m) that centres the pads on `can` where it stands, beside the arm's centre line."""
    size_x = layout.problem.can_sizes[can][0]
    offset = (state.cans[can].x + 0.5 * size_x) - (state.arm_x + 0.5 * layout.problem.arm_width)
    return offset * layout.scale


class Gantry:
    """The gantry arm: the RDDL arm made of slide joints, a telescoping wrist and a parallel gripper."""

    name = "gantry"
    hand_body = PREFIX + "hand"
    front_posts = True
    post_setback = 0.0

    def make_layout(self, problem: Problem) -> Layout:
        """The gantry's layout: 5 cm per unit, boards 18 cm apart."""
        return make_layout(problem)

    def build(self, spec: mujoco.MjSpec, layout: Layout) -> None:
        """Attaches gantry.xml, with its boom, pads and joint ranges fitted to the instance."""
        arm = mujoco.MjSpec.from_file(str(MODEL))
        _fit_arm(arm, layout)
        spec.worldbody.add_frame().attach_body(arm.body("gantry"), PREFIX, "")

    def bind(self, model: mujoco.MjModel, layout: Layout) -> "GantryRig":
        """The gantry's joints, actuators and pads in `model`."""
        return GantryRig(model, layout)

    def hand_camera(self, layout: Layout) -> tuple[str, list[float]]:
        """On the z carriage (at the working board's top, on the boom's x), in front of the safe position."""
        front = layout.world_y(layout.problem.safe_y) - 0.5 * COLUMN_SETBACK
        return PREFIX + "carriage_z", [0.12, front, CAN_HEIGHT + 0.03]


class GantryRig:
    """The gantry compiled into one scene."""

    def __init__(self, model: mujoco.MjModel, layout: Layout) -> None:
        self.layout = layout
        joint = lambda n: model.joint(PREFIX + n)  # noqa: E731
        self.qpos = {n: int(model.jnt_qposadr[joint(n).id]) for n in JOINTS}
        self.dofs = np.array([int(model.jnt_dofadr[joint(n).id]) for n in JOINTS])
        self.actuators = np.array([model.actuator(PREFIX + ACTUATOR_OF[a]).id for a in AXES])
        self.speeds = np.empty(model.nu)
        self.speeds[self.actuators] = [SPEEDS[a] for a in AXES]
        self.hand = model.body(PREFIX + "hand").id
        self.grip_geoms = (model.geom(PREFIX + "pad_left_collision").id, model.geom(PREFIX + "pad_right_collision").id)
        self._servo = np.array([self.qpos[SERVO_JOINTS[a]] for a in AXES if a in SERVO_JOINTS])
        self._servo_axes = np.array([i for i, a in enumerate(AXES) if a in SERVO_JOINTS])
        self._nu = model.nu

    def home(self, data: mujoco.MjData, state: SymbolicState) -> np.ndarray:
        """The boom at the state's x, tip y and board; hand raised, pads closed."""
        targets = arm_targets(self.layout, state)
        for name, value in (("arm_x", targets.x), ("arm_y", targets.y), ("arm_z", targets.z)):
            data.qpos[self.qpos[name]] = value
        return self._ctrl(targets)

    def motion(self, primitive: Primitive, before: SymbolicState, after: SymbolicState, ctrl: np.ndarray,
               data: mujoco.MjData) -> Sequence[Segment] | Refusal:
        """Every step is a path of set-points: the gantry reaches whatever the domain allows. It aims by the
        predicted state alone and ignores `data`: a can it regrasps drifts 0.03 mm per cycle (benchmarks/regrasp_drift.py)."""
        start = self._targets(ctrl)
        layout, kind, can = self.layout, primitive.kind, primitive.can
        if kind == "hold":
            return [self._segment(start)]
        if kind == "close-on-air":
            return [self._segment(start.with_(grip=open_grip(layout, can))), self._segment(start)]
        final = arm_targets(layout, after)
        if kind == "pick-up":
            return self._pick_up(start, final, before, can)
        if kind == "put-down":
            return self._put_down(start, final, can)
        # x, then y, then z: the order in which the domain checks a step's collisions. A move is
        # move_x then move_y from the pose after move_x; extend and retract move in y only;
        # change-shelf moves in z only, in the safe position.
        along_x = start.with_(x=final.x)
        return [self._segment(along_x), self._segment(along_x.with_(y=final.y)), self._segment(final)]

    def pose(self, data: mujoco.MjData) -> ArmPose:
        """The boom's x less half the arm, its tip, and the carriage's height."""
        layout = self.layout
        return ArmPose(
            x=layout.units_x(float(data.qpos[self.qpos["arm_x"]])) - 0.5 * layout.problem.arm_width,
            y=layout.units_y(float(data.qpos[self.qpos["arm_y"]])),
            board=float(data.qpos[self.qpos["arm_z"]]),
        )

    def grips(self, can_geom: int, touching: set[frozenset[int]]) -> bool:
        """Both pads touch the can."""
        return all(frozenset((can_geom, pad)) in touching for pad in self.grip_geoms)

    def settled(self, data: mujoco.MjData, ctrl: np.ndarray) -> bool:
        """Every slide within SETTLE_POSITION of its set-point and slower than SETTLE_SPEED."""
        error = np.abs(data.qpos[self._servo] - ctrl[self.actuators[self._servo_axes]])
        return bool(np.max(error) <= SETTLE_POSITION and np.max(np.abs(data.qvel[self.dofs])) <= SETTLE_SPEED)

    def _pick_up(self, start: JointTargets, final: JointTargets, before: SymbolicState, can: str) -> list[Segment]:
        """From above: the raised hand opens over the can, comes down around it inside its footprint,
        closes, lifts it and centres it on the arm, where the domain's pick-up puts it."""
        layout = self.layout
        over = start.with_(shift=grasp_shift(layout, before, can), grip=open_grip(layout, can))
        around = over.with_(reach=final.reach, lower=final.lower)
        closed = around.with_(grip=final.grip)
        return [
            self._segment(over), self._segment(over.with_(reach=final.reach)), self._segment(around),
            self._segment(closed, grasp=can), self._segment(closed.with_(z=final.z)), self._segment(final),
        ]

    def _put_down(self, start: JointTargets, final: JointTargets, can: str) -> list[Segment]:
        """Lowers the can onto the board, lets go, opens inside its footprint, and raises the hand off it."""
        lowered = start.with_(z=final.z)
        opened = lowered.with_(grip=open_grip(self.layout, can))
        return [
            self._segment(lowered), self._segment(opened, release=can),
            self._segment(opened.with_(lower=final.lower)), self._segment(final),
        ]

    def _segment(self, targets: JointTargets, release: str | None = None, grasp: str | None = None) -> Segment:
        return Segment(self._ctrl(targets)[None, :], release=release, grasp=grasp)

    def _ctrl(self, targets: JointTargets) -> np.ndarray:
        ctrl = np.zeros(self._nu)
        ctrl[self.actuators] = astuple(targets)
        return ctrl

    def _targets(self, ctrl: np.ndarray) -> JointTargets:
        return JointTargets(*(float(v) for v in ctrl[self.actuators]))


def _fit_arm(spec: mujoco.MjSpec, layout: Layout) -> None:
    """Sizes the boom from SIZE_X_a, ranges the joints over the instance and fits the hand to its cans."""
    problem, s = layout.problem, layout.scale
    bounds = problem.bounds
    safe_y = layout.world_y(problem.safe_y)
    column_y = safe_y - COLUMN_SETBACK
    # The boom runs back from the tip through the column even at full extension.
    boom_length = layout.shelf_depth - column_y + 2 * POST_SIZE
    half_width = 0.5 * BOOM_FILL * problem.arm_width * s
    for geom in ("boom", "boom_collision"):
        spec.geom(geom).size = [half_width, 0.5 * boom_length, 0.5 * BOOM_HEIGHT]
        spec.geom(geom).pos = [0, -0.5 * boom_length, 0.5 * CAN_HEIGHT]
    spec.site("tip").pos = [0, 0, 0.5 * CAN_HEIGHT]
    widest = max(size[0] for size in problem.can_sizes.values())
    deepest = max(size[1] for size in problem.can_sizes.values())
    ranges = {
        "arm_x": (layout.world_x(bounds.x0 + 0.5 * problem.arm_width), layout.world_x(bounds.x1 - 0.5 * problem.arm_width)),
        "arm_y": (safe_y, layout.shelf_depth),
        "arm_z": (0.0, max(layout.board_tops.values()) + CAN_HEIGHT),
        "reach": (0.0, (problem.epsilon + deepest) * s + pad_length(layout)),
        "shift": (-0.5 * widest * s, 0.5 * widest * s),
        "lower": (0.0, PAD_RISE),
        "pad_left": (0.0, 0.5 * widest * s),
        "pad_right": (0.0, 0.5 * widest * s),
    }
    for joint, (low, high) in ranges.items():
        spec.joint(joint).range = [low - JOINT_MARGIN, high + JOINT_MARGIN]
    _fit_hand(spec, layout)
    for geom, pos in (("column", 0.5 * layout.top), ("block", 0.5 * CAN_HEIGHT)):
        spec.geom(geom).pos = [0, column_y, pos]
    spec.geom("column").size = [0.025, 0.025, 0.5 * layout.top]
    spec.geom("rail").pos = [0, column_y, 0.01]
    spec.geom("rail").size = [0.5 * layout.shelf_width + 0.1, 0.03, 0.01]


def _fit_hand(spec: mujoco.MjSpec, layout: Layout) -> None:
    """Sizes the pads to the thinnest can and hangs the hand raised, its pads above every can's top.

    At zero reach the pads end at the tip; `lower` brings them down by PAD_RISE onto a can."""
    length = pad_length(layout)
    centre = 0.5 * (PAD_BOTTOM + PAD_TOP)
    spec.body("hand").pos = [0, -0.5 * length, centre + PAD_RISE]
    for side, sign in (("pad_left", -1.0), ("pad_right", 1.0)):
        for geom in (side, f"{side}_collision"):
            spec.geom(geom).size = [0.5 * PAD_THICKNESS, 0.5 * length, 0.5 * (PAD_TOP - PAD_BOTTOM)]
            spec.geom(geom).pos = [sign * 0.5 * PAD_THICKNESS, 0, 0]
    span = max(layout.can_radii.values()) + GRIP_CLEARANCE + PAD_THICKNESS
    palm_z = 0.5 * (PAD_TOP - PAD_BOTTOM) + 0.5 * PALM_THICKNESS
    spec.geom("palm").size = [span, 0.5 * length, 0.5 * PALM_THICKNESS]
    spec.geom("palm").pos = [0, 0, palm_z]
    reach = spec.joint("reach").range[1]
    spec.geom("wrist").size = [0.003, 0.5 * reach, 0.003]
    spec.geom("wrist").pos = [0, -0.5 * reach, palm_z]
