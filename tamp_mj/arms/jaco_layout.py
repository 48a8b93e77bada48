"""Where the Jaco's instance stands in metres: the board pitch, the hand's heights, the rail's offset (its limits and scale rule: tamp_mj.arms.limits)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tamp_mj.arms.limits import JACO_REACH_FAR, jaco_can_radius, jaco_scale
from tamp_mj.layout import BOARD_THICKNESS, BOTTOM_BOARD_TOP, CAN_HEIGHT, LIFT, Layout
from tamp_mj.symbolic_state import SymbolicState

if TYPE_CHECKING:
    from tamp_mj.problem import Problem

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


def make_jaco_layout(problem: Problem) -> Layout:
    """Boards HEADROOM apart over the cans' tops, cans inscribed JACO_FINGER_ROOM inside their footprints."""
    scale = jaco_scale(problem)
    pitch = BOARD_THICKNESS + CAN_HEIGHT + HEADROOM
    board_tops = {shelf: BOTTOM_BOARD_TOP + i * pitch for i, shelf in enumerate(problem.shelves)}
    radii = {can: jaco_can_radius(size, scale) for can, size in problem.can_sizes.items()}
    return Layout(problem, board_tops, radii, scale, HEADROOM)


def rail_offset(layout: Layout, pinch_y: float) -> float:
    """How far (m) to the +x side of the pinch site the carriage stands when the pinch site is at `pinch_y`."""
    (near, wide), (far, narrow) = RAIL_OFFSETS
    return float(np.interp(pinch_y - carriage_y(layout), (near, far), (wide, narrow)))


def carriage_y(layout: Layout) -> float:
    """The rail's y: the pinch site reaches the shelves' back edge at the far end of its band."""
    return layout.shelf_depth - JACO_REACH_FAR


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
