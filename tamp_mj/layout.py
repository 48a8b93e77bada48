"""Where an instance's shelves and cans are in metres, for any arm: the map from RDDL units at an arm's scale,
and the dimensions every arm shares. Each arm's own scale and sizes are in tamp_mj/arms/."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping

import numpy as np

from tamp_mj.symbolic_state import SymbolicState

if TYPE_CHECKING:
    from tamp_mj.problem import Problem

CAN_HEIGHT = 0.10
"""Cans are 10 cm tall; RDDL has no heights, this only sets the shelf pitch and the arm's height."""

BOARD_THICKNESS = 0.02
"""A shelf board's thickness."""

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
    scale: float
    """Metres per RDDL unit: each arm's own (tamp_mj/arms/)."""
    headroom: float
    """Air between a can's top and the board above (m): each arm's own."""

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
