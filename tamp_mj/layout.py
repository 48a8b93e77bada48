"""Where an instance's shelves, cans and arm are in metres: the scale and the map from RDDL units."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping

import numpy as np

from tamp_mj.symbolic_state import SymbolicState

if TYPE_CHECKING:
    from tamp_mj.problem import Problem

METRES_PER_UNIT = 0.05
"""The gantry's scale (each arm has its own, tamp_mj/arms/): an RDDL unit is 5 cm, so the paper's 10 x 10 shelf is
50 cm square and its 1 x 1 can a 3.8 cm wide, 10 cm tall can in a 5 cm footprint."""

CAN_HEIGHT = 0.10
"""Cans are 10 cm tall; RDDL has no heights, this only sets the shelf pitch and the arm's height."""

BOOM_FILL = 0.9
"""The boom's width as a fraction of SIZE_X_a: a boom that passes a can edge to edge, as the
domain allows, keeps a few millimetres of air instead of rubbing on it."""

BOOM_HEIGHT = 0.04
"""The boom's thickness; it sits at a can's mid-height so it hits exactly the cans the domain says it sweeps."""

GRIP_CLEARANCE = 0.003
"""How far beyond a can's surface the open pads stand, so coming down around it never touches it:
more than ten times the largest distance (0.2 mm) between a can and its predicted place."""

GRIP_SQUEEZE = 0.004
"""How far inside a can's surface the closed pads aim: the position error that makes the grip force."""

PAD_THICKNESS = 0.002
"""A finger pad's thickness in x."""

KEEP_OUT_MARGIN = 0.001
"""Air between an open pad's outer face and the edge of the can's RDDL footprint."""

PAD_ROOM = GRIP_CLEARANCE + PAD_THICKNESS + KEEP_OUT_MARGIN
"""How far inside its RDDL footprint a can's cylinder stands, on every side: room for an open pad.
A footprint is a keep-out box that holds the can and the pads that grasp it, so cans whose
footprints touch (the domain allows it) never touch, nor do the pads around one touch the other,
a shelf's frame or anything else outside the footprint."""

MIN_CAN_RADIUS = 0.005
"""The thinnest can the mirror builds (m). Measured: cans of 2.75 mm radius and less spin up on their
boards until the simulation blows up (their inertia about the axis is tiny); 4 mm works; 5 mm keeps
a margin, and is more than the GRIP_SQUEEZE by which the closed pads aim inside a can's surface."""

PAD_BOTTOM = 0.065
"""Height of the lowered pads' bottom above the board: they grasp a can's upper part."""

PAD_TOP = 0.105
"""Height of the lowered pads' top: above the can's top, where the palm joins them."""

PAD_RISE = 0.045
"""How far the hand lifts the pads off a can: raised, their bottom is 1 cm above every can's top
and their top 1 cm under the board above, so the hand travels over cans without touching any."""

BOARD_THICKNESS = 0.02
"""A shelf board's thickness."""

HEADROOM = 0.06
"""Air between a can's top and the board above: room for the raised hand and a lifted can."""

POST_SIZE = 0.02
"""Side of the shelves' frame's square corner posts (m); they stand outside the boards' x range, so
outside every footprint the domain can give a can or the arm."""

BOTTOM_BOARD_TOP = 0.30
"""Height of the bottom board's top above the floor."""

LIFT = 0.005
"""A held can is carried this far above its board, so it never drags on it; well above
abstraction.SUPPORT_TOLERANCE so a carried can never reads as standing on the shelf."""


@dataclass(frozen=True)
class Layout:
    """The metric geometry of one problem: board heights, can radii and the unit-to-metre maps."""

    problem: Problem
    board_tops: Mapping[str, float]
    can_radii: Mapping[str, float]
    pad_length: float
    """The gantry's pads' length (m); the Jaco's hand does not use it."""
    scale: float = METRES_PER_UNIT
    """Metres per RDDL unit."""
    headroom: float = HEADROOM
    """Air between a can's top and the board above (m)."""

    @property
    def centre_x(self) -> float:
        """The shelves' centre in x, in RDDL units; the world's x = 0."""
        return 0.5 * (self.problem.bounds.x0 + self.problem.bounds.x1)

    def world_x(self, x: float) -> float:
        """World x (m) of an RDDL x."""
        return (x - self.centre_x) * self.scale

    def world_y(self, y: float) -> float:
        """World y (m) of an RDDL y; the shelves' front edge is at y = 0."""
        return (y - self.problem.bounds.y0) * self.scale

    def units_x(self, x: float) -> float:
        """RDDL x of a world x (m)."""
        return x / self.scale + self.centre_x

    def units_y(self, y: float) -> float:
        """RDDL y of a world y (m)."""
        return y / self.scale + self.problem.bounds.y0

    @property
    def shelf_width(self) -> float:
        """A board's extent in x (m)."""
        return (self.problem.bounds.x1 - self.problem.bounds.x0) * self.scale

    @property
    def shelf_depth(self) -> float:
        """A board's extent in y (m)."""
        return (self.problem.bounds.y1 - self.problem.bounds.y0) * self.scale

    @property
    def top(self) -> float:
        """Height of the stack's top, above the highest shelf's headroom (m)."""
        return max(self.board_tops.values()) + CAN_HEIGHT + self.headroom


def can_radius(size: tuple[float, float]) -> float:
    """The radius (m) of the cylinder standing in a footprint of `size` RDDL units, PAD_ROOM inside it."""
    return 0.5 * min(size) * METRES_PER_UNIT - PAD_ROOM


def make_layout(problem: Problem) -> Layout:
    """The layout of a problem: boards stacked bottom-up in instance order, cans inscribed in their footprints."""
    pitch = BOARD_THICKNESS + CAN_HEIGHT + HEADROOM
    board_tops = {shelf: BOTTOM_BOARD_TOP + i * pitch for i, shelf in enumerate(problem.shelves)}
    radii = {can: can_radius(size) for can, size in problem.can_sizes.items()}
    # Pads as long as the thinnest can is wide: centred on any can's middle they
    # stay inside its footprint, so they never reach a neighbour behind or in front of it.
    pad_length = 2.0 * min(radii.values())
    return Layout(problem, board_tops, radii, pad_length)


def can_position(layout: Layout, can: str, state: SymbolicState) -> np.ndarray:
    """The world position (m) of a can's centre in `state`; a held can rides LIFT above the working shelf."""
    size_x, size_y = layout.problem.can_sizes[can]
    place = state.cans[can]
    shelf = place.shelf if place.shelf is not None else state.working_shelf
    lift = LIFT if place.shelf is None else 0.0
    return np.array([
        layout.world_x(place.x + 0.5 * size_x),
        layout.world_y(place.y + 0.5 * size_y),
        layout.board_tops[shelf] + 0.5 * CAN_HEIGHT + lift,
    ])
