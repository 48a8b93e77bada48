"""Where an instance's shelves, cans and arm are in metres: the scale and the map from RDDL units."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from tamp_mj.problem import Problem

METRES_PER_UNIT = 0.05
"""The one scale of the physical mirror: an RDDL unit is 5 cm, so the paper's 10 x 10 shelf is
50 cm square and its 1 x 1 can a 4 cm wide, 10 cm tall can in a 5 cm footprint."""

CAN_HEIGHT = 0.10
"""Cans are 10 cm tall; RDDL has no heights, this only sets the shelf pitch and the arm's height."""

CAN_FILL = 0.8
"""A can's diameter as a fraction of its footprint's shorter side: the cylinder lies strictly inside
the RDDL footprint, so footprints that touch (allowed by the domain) never make cans touch."""

BOOM_FILL = 0.9
"""The boom's width as a fraction of SIZE_X_a: a boom that passes a can edge to edge, as the
domain allows, keeps a few millimetres of air instead of rubbing on it."""

BOOM_HEIGHT = 0.04
"""The boom's thickness; it sits at a can's mid-height so it hits exactly the cans the domain says it sweeps."""

PAD_THICKNESS = 0.003
"""A finger pad's thickness in x."""

PAD_HEIGHT = 0.05
"""A finger pad's height, centred at a can's mid-height."""

BOARD_THICKNESS = 0.02
"""A shelf board's thickness."""

HEADROOM = 0.06
"""Air between a can's top and the board above: room for the boom, the pads and a lifted can."""

BOTTOM_BOARD_TOP = 0.30
"""Height of the bottom board's top above the floor."""

LIFT = 0.005
"""A held can is carried this far above its board, so it never drags on it; well above
abstraction.SUPPORT_TOLERANCE so a carried can never reads as standing on the shelf."""

GRIP_CLEARANCE = 0.004
"""How far beyond a can's surface the open pads stand, so opening and reaching never touch it."""

GRIP_SQUEEZE = 0.004
"""How far inside a can's surface the closed pads aim: the position error that makes the grip force."""


@dataclass(frozen=True)
class Layout:
    """The metric geometry of one problem: board heights, can radii and the unit-to-metre maps."""

    problem: Problem
    board_tops: Mapping[str, float]
    can_radii: Mapping[str, float]
    pad_length: float

    @property
    def scale(self) -> float:
        """Metres per RDDL unit."""
        return METRES_PER_UNIT

    @property
    def centre_x(self) -> float:
        """The shelves' centre in x, in RDDL units; the world's x = 0."""
        return 0.5 * (self.problem.bounds.x0 + self.problem.bounds.x1)

    def world_x(self, x: float) -> float:
        """World x (m) of an RDDL x."""
        return (x - self.centre_x) * METRES_PER_UNIT

    def world_y(self, y: float) -> float:
        """World y (m) of an RDDL y; the shelves' front edge is at y = 0."""
        return (y - self.problem.bounds.y0) * METRES_PER_UNIT

    def units_x(self, x: float) -> float:
        """RDDL x of a world x (m)."""
        return x / METRES_PER_UNIT + self.centre_x

    def units_y(self, y: float) -> float:
        """RDDL y of a world y (m)."""
        return y / METRES_PER_UNIT + self.problem.bounds.y0

    @property
    def shelf_width(self) -> float:
        """A board's extent in x (m)."""
        return (self.problem.bounds.x1 - self.problem.bounds.x0) * METRES_PER_UNIT

    @property
    def shelf_depth(self) -> float:
        """A board's extent in y (m)."""
        return (self.problem.bounds.y1 - self.problem.bounds.y0) * METRES_PER_UNIT

    @property
    def top(self) -> float:
        """Height of the stack's top, above the highest shelf's headroom (m)."""
        return max(self.board_tops.values()) + CAN_HEIGHT + HEADROOM


def make_layout(problem: Problem) -> Layout:
    """The layout of a problem: boards stacked bottom-up in instance order, cans inscribed in their footprints."""
    pitch = BOARD_THICKNESS + CAN_HEIGHT + HEADROOM
    board_tops = {shelf: BOTTOM_BOARD_TOP + i * pitch for i, shelf in enumerate(problem.shelves)}
    radii = {can: 0.5 * CAN_FILL * min(size) * METRES_PER_UNIT for can, size in problem.can_sizes.items()}
    # Pads as long as the thinnest can is wide: centred on any can's middle they
    # stay inside its footprint, so they never reach a neighbour behind it.
    pad_length = 2.0 * min(radii.values())
    return Layout(problem, board_tops, radii, pad_length)
