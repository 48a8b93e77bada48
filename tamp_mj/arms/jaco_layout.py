"""Where the Jaco's instance stands in metres: the scale rule, the board pitch, the hand's heights, and its limits."""

from __future__ import annotations

import numpy as np

from tamp_mj.errors import InstanceError
from tamp_mj.layout import BOARD_THICKNESS, BOTTOM_BOARD_TOP, CAN_HEIGHT, LIFT, Layout
from tamp_mj.problem import Problem
from tamp_mj.symbolic_state import SymbolicState

REACH_NEAR, REACH_FAR = 0.07, 0.91
"""The band of the pinch site's y ahead of the carriage (m) over which the hand-down IK solves without
changing branch, with the rail at rail_offset and the shoulder SHOULDER_HEIGHT over the board
(measured: 0.05 to 0.925)."""

REACH_SPAN = REACH_FAR - REACH_NEAR

MAX_SCALE = 0.05
"""The Jaco never works at a larger scale than the gantry's: 5 cm per unit."""

RAIL_OFFSETS = ((0.05, 0.28), (0.45, 0.20))
"""(pinch site's y ahead of the carriage, the carriage's x offset to the +x side of the pinch site), in
metres: interpolated between, constant beyond. Close in, the carriage stands further aside so that the
folded arm keeps one branch; from 0.45 m on, 0.2 m keeps the stretched arm off its wrist limits."""

SHOULDER_HEIGHT = 0.36
"""The shoulder's height (m) above the working board's top: the upper arm and forearm swing in a slab
about 0.19 to 0.32 m above the pinch site (measured), over every can and under the board above."""

GRASP_HEIGHT = CAN_HEIGHT - 0.03
"""The pinch site's height over the board when the fingers close on a can: 3 cm under its top."""

RAISE = 0.07
"""How far over GRASP_HEIGHT the free hand travels: its open fingers clear every can's top."""

CARRY = LIFT
"""How far a held can is carried over its board."""

HEADROOM = 0.42
"""Air between a can's top and the board above: the raised hand, the wrist and the arm's slab."""

FINGER_ROOM = 0.003
"""Metres by which a can's cylinder stands inside its footprint on every side."""

MIN_CAN_RADIUS = 0.01
"""The thinnest can the three fingers close on (m): they meet at the pinch site when fully closed."""


def jaco_scale(problem: Problem) -> float:
    """Metres per RDDL unit: the rule is that the pinch site's whole run in y, from the safe position to
    the shelves' back edge, fits the Jaco's reach band; never more than MAX_SCALE."""
    run = problem.bounds.y1 - problem.safe_y
    return min(MAX_SCALE, REACH_SPAN / run)


def make_jaco_layout(problem: Problem) -> Layout:
    """Boards HEADROOM apart over the cans' tops, cans inscribed FINGER_ROOM inside their footprints."""
    scale = jaco_scale(problem)
    pitch = BOARD_THICKNESS + CAN_HEIGHT + HEADROOM
    board_tops = {shelf: BOTTOM_BOARD_TOP + i * pitch for i, shelf in enumerate(problem.shelves)}
    radii = {can: 0.5 * min(size) * scale - FINGER_ROOM for can, size in problem.can_sizes.items()}
    return Layout(problem, board_tops, radii, pad_length=0.0, scale=scale, headroom=HEADROOM)


def check_jaco_limits(problem: Problem) -> None:
    """InstanceError naming the file, the fluent and the reason if the Jaco's hand cannot close on a can."""
    scale = jaco_scale(problem)
    for can, size in problem.can_sizes.items():
        radius = 0.5 * min(size) * scale - FINGER_ROOM
        if radius < MIN_CAN_RADIUS:
            fluent = f"SIZE_X_c({can})" if size[0] <= size[1] else f"SIZE_Y_c({can})"
            need = 2 * (MIN_CAN_RADIUS + FINGER_ROOM) / scale
            raise InstanceError(
                problem.instance_path, fluent,
                f"{min(size):g} units is too small for the Jaco's hand: at {scale * 100:.2f} cm per unit (the scale at which "
                f"{problem.bounds.y1 - problem.safe_y:g} units from the safe position to the back edge fit its reach) "
                f"a can needs at least {need:.2f} units",
            )


def rail_offset(layout: Layout, pinch_y: float) -> float:
    """How far (m) to the +x side of the pinch site the carriage stands when the pinch site is at `pinch_y`."""
    (near, wide), (far, narrow) = RAIL_OFFSETS
    return float(np.interp(pinch_y - carriage_y(layout), (near, far), (wide, narrow)))


def carriage_y(layout: Layout) -> float:
    """The rail's y: the pinch site reaches the shelves' back edge at the far end of its band."""
    return layout.shelf_depth - REACH_FAR


def pinch_target(layout: Layout, state: SymbolicState, height: float, reach: float = 0.0) -> np.ndarray:
    """The pinch site (m) over the arm's centre line `reach` metres ahead of the tip, `height` over the working board."""
    problem = layout.problem
    return np.array([
        layout.world_x(state.arm_x + 0.5 * problem.arm_width),
        layout.world_y(state.arm_y) + reach,
        layout.board_tops[state.working_shelf] + height,
    ])


def held_reach(layout: Layout, state: SymbolicState) -> float:
    """How far (m) ahead of the tip the pinch site holds the held can's centre (0 with a free hand)."""
    if state.held_can is None:
        return 0.0
    can = state.held_can
    return (state.cans[can].y + 0.5 * layout.problem.can_sizes[can][1] - state.arm_y) * layout.scale
