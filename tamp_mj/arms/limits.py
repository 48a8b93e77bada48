"""What each arm can realise of what the domain allows: the limits the validator applies, per arm.

An instance beyond an arm's limits is refused when it is loaded for that arm (`check_instance`); a step
beyond them is named before any physics runs (`step_violation`, over a whole plan in tamp_mj.realisable).
The problem and the arms' rigs both read these numbers, so this module imports neither (only the gantry's
layout constants)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np

from tamp_mj.errors import InstanceError
from tamp_mj.geometry import Rect
from tamp_mj.arms.gantry_layout import METRES_PER_UNIT, MIN_CAN_RADIUS, PAD_ROOM
from tamp_mj.symbolic_state import SymbolicState
from tamp_mj.validation import Violation

if TYPE_CHECKING:
    from tamp_mj.problem import Problem

MIN_CAN_SIDE = 2.0 * (PAD_ROOM + MIN_CAN_RADIUS) / METRES_PER_UNIT
"""The shortest side (RDDL units) of a footprint that holds a can of MIN_CAN_RADIUS and the gantry's open
pads around it: 0.44 units (2.2 cm)."""

SIDE_SLACK = 1e-9
"""RDDL units by which a side may fall short of MIN_CAN_SIDE through rounding and still count as it."""

GAP_SLACK = 1e-9
"""RDDL units by which the fingers' keep-off distance may fall short through rounding and still count as kept."""

JACO_REACH_NEAR, JACO_REACH_FAR = 0.07, 0.91
"""The band of the Jaco's pinch site's y ahead of its carriage (m) over which the hand-down IK solves
without changing branch (measured: 0.05 to 0.925)."""

JACO_REACH_SPAN = JACO_REACH_FAR - JACO_REACH_NEAR

JACO_MAX_SCALE = 0.05
"""The Jaco never works at a larger scale than the gantry's: 5 cm per unit."""

JACO_FINGER_ROOM = 0.003
"""Metres by which a can's cylinder stands inside its footprint on every side, for the Jaco."""

JACO_MIN_CAN_RADIUS = 0.01
"""The thinnest can the Jaco's three fingers close on (m): they meet at the pinch site when fully closed."""

JACO_CLEARANCE = 0.003
"""Metres the Jaco and the can it holds keep from every board and every can but the grasped one, at every
waypoint, by the predicted places of the cans: checked before anything is sent (tamp_mj.arms.jaco_motion),
and here, for the fingers, against the cans' cylinders. A can stands to within 0.2 mm of its predicted
place, the arm's servos track their set-points to about a millimetre."""

FINGER_REACH = (
    (0.01, ((0.0000, 0.0350, -0.0100, 0.0194), (-0.0298, 0.0021, 0.0000, 0.0481), (-0.0355, 0.0000, -0.0193, 0.0077)),
           ((0.0000, 0.0301, -0.0113, 0.0184), (-0.0298, 0.0021, 0.0000, 0.0481), (-0.0307, 0.0005, -0.0183, 0.0093))),
    (0.015, ((0.0000, 0.0380, -0.0092, 0.0200), (-0.0298, 0.0021, 0.0000, 0.0481), (-0.0384, 0.0000, -0.0199, 0.0068)),
           ((0.0000, 0.0330, -0.0106, 0.0189), (-0.0298, 0.0021, 0.0000, 0.0481), (-0.0330, 0.0000, -0.0188, 0.0085))),
    (0.02, ((0.0000, 0.0422, -0.0081, 0.0208), (-0.0303, 0.0012, 0.0000, 0.0482), (-0.0422, 0.0000, -0.0208, 0.0059)),
           ((0.0000, 0.0361, -0.0097, 0.0196), (-0.0298, 0.0021, 0.0000, 0.0481), (-0.0367, 0.0000, -0.0196, 0.0074))),
    (0.025, ((0.0000, 0.0470, -0.0067, 0.0218), (-0.0355, -0.0088, 0.0000, 0.0493), (-0.0471, 0.0000, -0.0217, 0.0050)),
           ((0.0000, 0.0409, -0.0084, 0.0206), (-0.0302, 0.0015, 0.0000, 0.0482), (-0.0413, 0.0000, -0.0205, 0.0062))),
    (0.03, ((0.0000, 0.0515, -0.0052, 0.0228), (-0.0400, -0.0156, 0.0000, 0.0502), (-0.0519, 0.0000, -0.0226, 0.0041)),
           ((0.0000, 0.0457, -0.0071, 0.0216), (-0.0340, -0.0063, 0.0000, 0.0490), (-0.0458, 0.0000, -0.0214, 0.0052))),
    (0.035, ((0.0000, 0.0571, -0.0037, 0.0237), (-0.0453, -0.0217, 0.0000, 0.0513), (-0.0570, 0.0000, -0.0235, 0.0032)),
           ((0.0000, 0.0503, -0.0057, 0.0226), (-0.0394, -0.0150, 0.0000, 0.0501), (-0.0506, 0.0000, -0.0223, 0.0043))),
    (0.04, ((0.0000, 0.0648, -0.0022, 0.0244), (-0.0506, -0.0270, 0.0000, 0.0523), (-0.0647, 0.0000, -0.0248, 0.0023)),
           ((0.0000, 0.0547, -0.0042, 0.0235), (-0.0444, -0.0207, 0.0000, 0.0512), (-0.0549, 0.0000, -0.0231, 0.0035))),
    (0.045, ((0.0000, 0.0718, -0.0012, 0.0251), (-0.0556, -0.0320, 0.0000, 0.0533), (-0.0717, 0.0000, -0.0260, 0.0013)),
           ((0.0000, 0.0618, -0.0028, 0.0242), (-0.0496, -0.0260, 0.0000, 0.0521), (-0.0617, 0.0000, -0.0243, 0.0027))),
    (0.05, ((0.0000, 0.0779, -0.0003, 0.0256), (-0.0643, -0.0377, 0.0000, 0.0548), (-0.0778, 0.0000, -0.0270, 0.0006)),
           ((0.0000, 0.0683, -0.0017, 0.0249), (-0.0546, -0.0311, 0.0000, 0.0531), (-0.0683, 0.0000, -0.0254, 0.0019))),
    (0.055, ((0.0000, 0.0830, 0.0006, 0.0265), (-0.0724, -0.0428, 0.0000, 0.0561), (-0.0830, 0.0000, -0.0279, -0.0002)),
           ((0.0000, 0.0740, -0.0009, 0.0254), (-0.0623, -0.0359, 0.0000, 0.0544), (-0.0739, 0.0000, -0.0264, 0.0010))),
    (0.06, ((0.0000, 0.0875, 0.0017, 0.0275), (-0.0788, -0.0476, 0.0000, 0.0572), (-0.0874, 0.0000, -0.0286, -0.0011)),
           ((0.0000, 0.0790, -0.0001, 0.0258), (-0.0693, -0.0409, 0.0000, 0.0556), (-0.0789, 0.0000, -0.0272, 0.0005))),
    (0.065, ((0.0000, 0.0912, 0.0033, 0.0284), (-0.0841, -0.0519, 0.0000, 0.0580), (-0.0911, 0.0000, -0.0292, -0.0024)),
           ((0.0000, 0.0832, 0.0007, 0.0265), (-0.0751, -0.0449, 0.0000, 0.0566), (-0.0831, 0.0000, -0.0279, -0.0002))),
    (0.07, ((0.0000, 0.0944, 0.0044, 0.0292), (-0.0885, -0.0572, 0.0000, 0.0588), (-0.0943, 0.0000, -0.0297, -0.0042)),
           ((0.0000, 0.0868, 0.0015, 0.0274), (-0.0800, -0.0484, 0.0000, 0.0574), (-0.0866, 0.0000, -0.0285, -0.0010))),
)
"""Where the Jaco's three fingers reach at a can's height, by the can's radius (m): one (x0, x1, y0, y1) box
per finger, in metres about the can's axis, with the fingers opened around the can (FINGER_SLACK off it),
then closed on it. Each is the bounding box of the finger's collision meshes below a height of JACO_CLEARANCE
over the can's top, measured every 5 mm of radius, widened by 0.5 mm and carried in to the can's axis, so that
interpolating between rows never falls short (tests/finger_reach.py measures them; tests/test_jaco_limits.py
checks this table against the meshes between its rows): the thumb on +x, a finger on -x, and a third finger
behind the can, whose tip closes past a can of under 2 cm radius without touching it."""

JACO_MAX_CAN_RADIUS = FINGER_REACH[-1][0]
"""The widest can (m) the Jaco's hand opens around: opened around a can of 7 cm radius its fingers stand at
0.22 rad, near their fully open 0.15 rad (GRIP_OPEN)."""


class Limits(Protocol):
    """One arm's limits: what of the domain's instances and steps the arm cannot realise."""

    def instance_violation(self, problem: Problem) -> Violation | None:
        """The fluent and the reason if the arm cannot realise `problem` at all."""

    def step_violation(self, problem: Problem, before: SymbolicState, after: SymbolicState) -> Violation | None:
        """The fluent and the reason if the arm cannot take the world from `before` to `after` (one primitive)."""


class GantryLimits:
    """The Cartesian gantry: its pads need room inside a can's footprint; every legal step is free."""

    def instance_violation(self, problem: Problem) -> Violation | None:
        for can, size in problem.can_sizes.items():
            if min(size) < MIN_CAN_SIDE - SIDE_SLACK:
                return _side_fluent(can, size), (
                    f"{min(size):g} units is too small for the physical mirror: a can's footprint must hold the can and "
                    f"the open pads around it, which needs at least {MIN_CAN_SIDE:.2f} units ({MIN_CAN_SIDE * METRES_PER_UNIT * 100:.1f} cm)"
                )
        return None

    def step_violation(self, problem: Problem, before: SymbolicState, after: SymbolicState) -> Violation | None:
        return None


class JacoLimits:
    """The Kinova Jaco: its reach sets the scale, its fingers need a can of some thickness, and room beside it."""

    def instance_violation(self, problem: Problem) -> Violation | None:
        scale = jaco_scale(problem)
        for can, size in problem.can_sizes.items():
            if jaco_can_radius(size, scale) > JACO_MAX_CAN_RADIUS:
                most = 2 * (JACO_MAX_CAN_RADIUS + JACO_FINGER_ROOM) / scale
                return _side_fluent(can, size), (
                    f"{min(size):g} units is too wide for the Jaco's hand: at {scale * 100:.2f} cm per unit its fingers open "
                    f"around a can whose shorter side is at most {most:.2f} units"
                )
            if jaco_can_radius(size, scale) < JACO_MIN_CAN_RADIUS:
                need = 2 * (JACO_MIN_CAN_RADIUS + JACO_FINGER_ROOM) / scale
                return _side_fluent(can, size), (
                    f"{min(size):g} units is too small for the Jaco's hand: at {scale * 100:.2f} cm per unit (the scale at which "
                    f"{problem.bounds.y1 - problem.safe_y:g} units from the safe position to the back edge fit its reach) "
                    f"a can needs at least {need:.2f} units"
                )
        return None

    def step_violation(self, problem: Problem, before: SymbolicState, after: SymbolicState) -> Violation | None:
        """The fingers around the can the step grasps, holds or lets go of, swept as the Jaco moves it (along x,
        then along y), must keep JACO_CLEARANCE off every other can's cylinder on the shelves the step works at."""
        can = before.held_can or after.held_can
        if can is None:
            return None
        scale = jaco_scale(problem)
        start, end = _centre(problem, before, can), _centre(problem, after, can)
        radius = jaco_can_radius(problem.can_sizes[can], scale)
        around, closed = finger_boxes(radius)
        # Along x, then along y, closed on the can; opened around it where it stands on the board.
        reaches = [_swept(box, start, (end[0], start[1]), scale) for box in closed]
        reaches += [_swept(box, (end[0], start[1]), end, scale) for box in closed]
        if before.held_can is None:
            reaches += [_swept(box, start, start, scale) for box in around]
        if after.held_can is None:
            reaches += [_swept(box, end, end, scale) for box in around]
        shelves = {before.working_shelf, after.working_shelf}
        for other in problem.cans:
            if other == can or before.cans[other].shelf not in shelves:
                continue
            centre = _centre(problem, before, other)
            keep_off = (jaco_can_radius(problem.can_sizes[other], scale) + JACO_CLEARANCE) / scale
            gap = min(_distance(reach, centre) for reach in reaches) - keep_off
            if gap < -GAP_SLACK:
                return _fluent(before, after, can), (
                    f"the Jaco's fingers around {can} would come {-gap * scale * 1000:.1f} mm too near {other}: they reach "
                    f"{_beyond(around, radius, scale)} units beyond {can}'s footprint along x and keep {JACO_CLEARANCE * 1000:.0f} mm "
                    f"off every other can ({scale * 100:.2f} cm per unit)"
                )
        return None


LIMITS: dict[str, Limits] = {"gantry": GantryLimits(), "jaco": JacoLimits()}
"""Each arm's limits, by the name `arm=` takes."""


def limits_of(arm: str) -> Limits:
    """The limits of the arm called `arm`; ValueError naming the choices for any other."""
    if arm not in LIMITS:
        raise ValueError(f"arm: unknown arm {arm!r}; choose one of {', '.join(LIMITS)}")
    return LIMITS[arm]


def check_instance(problem: Problem, arm: str) -> None:
    """Raises InstanceError naming the file, the fluent and the reason if `arm` cannot realise `problem`."""
    violation = limits_of(arm).instance_violation(problem)
    if violation is not None:
        raise InstanceError(problem.instance_path, *violation)


def jaco_scale(problem: Problem) -> float:
    """The Jaco's metres per RDDL unit: the pinch site's whole run in y, from the safe position to the shelves'
    back edge, fits its reach band; never more than JACO_MAX_SCALE."""
    run = problem.bounds.y1 - problem.safe_y
    return min(JACO_MAX_SCALE, JACO_REACH_SPAN / run)


def jaco_can_radius(size: tuple[float, float], scale: float) -> float:
    """The radius (m) of the Jaco's can in a footprint of `size` units, JACO_FINGER_ROOM inside it."""
    return 0.5 * min(size) * scale - JACO_FINGER_ROOM


def finger_boxes(radius: float) -> tuple[list[tuple[float, ...]], list[tuple[float, ...]]]:
    """FINGER_REACH at a can of `radius` (m), interpolated between its rows: the boxes around it and closed on it."""
    radii = [row[0] for row in FINGER_REACH]
    grips = []
    for grip in (1, 2):
        boxes = np.array([row[grip] for row in FINGER_REACH])
        grips.append([tuple(float(np.interp(radius, radii, boxes[:, k, i])) for i in range(4)) for k in range(3)])
    return grips[0], grips[1]


def _beyond(around: list[tuple[float, ...]], radius: float, scale: float) -> str:
    """How far (units) the opened fingers reach beyond a can's footprint along x."""
    return f"{(max(box[1] for box in around) - radius - JACO_FINGER_ROOM) / scale:.2f}"


def _centre(problem: Problem, state: SymbolicState, can: str) -> tuple[float, float]:
    """The centre (units) of `can`'s footprint in `state`."""
    size_x, size_y = problem.can_sizes[can]
    place = state.cans[can]
    return place.x + 0.5 * size_x, place.y + 0.5 * size_y


def _swept(box: tuple[float, float, float, float], a: tuple[float, float], b: tuple[float, float], scale: float) -> Rect:
    """The box (m, about a can's axis) moved in a straight line from centre `a` to `b` (units): a box in units."""
    x0, x1, y0, y1 = (v / scale for v in box)
    return Rect(min(a[0], b[0]) + x0, min(a[1], b[1]) + y0, max(a[0], b[0]) + x1, max(a[1], b[1]) + y1)


def _distance(rect: Rect, point: tuple[float, float]) -> float:
    """How far `point` lies outside `rect` (0 inside it)."""
    dx = max(rect.x0 - point[0], 0.0, point[0] - rect.x1)
    dy = max(rect.y0 - point[1], 0.0, point[1] - rect.y1)
    return (dx * dx + dy * dy) ** 0.5


def _fluent(before: SymbolicState, after: SymbolicState, can: str) -> str:
    """The fluent the step would break: the grasp, the put-down, or the arm's position."""
    if before.held_can is None:
        return f"holding({can})"
    if after.held_can is None:
        return f"on-shelf({can}, {after.working_shelf})"
    if before.working_shelf != after.working_shelf:
        return f"working-shelf({after.working_shelf})"
    return "x_position_a" if before.arm_x != after.arm_x else "y_position_a"


def _side_fluent(can: str, size: tuple[float, float]) -> str:
    """The fluent of `can`'s shorter side, the one that sets its radius."""
    return f"SIZE_X_c({can})" if size[0] <= size[1] else f"SIZE_Y_c({can})"
