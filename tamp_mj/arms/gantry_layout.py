"""Where the gantry's instance stands in metres: its scale, the cans inscribed in their footprints with room for
its pads, the boards' pitch, and the sizes of its boom and pads."""

from __future__ import annotations

from typing import TYPE_CHECKING

from tamp_mj.layout import BOARD_THICKNESS, BOTTOM_BOARD_TOP, CAN_HEIGHT, Layout

if TYPE_CHECKING:
    from tamp_mj.problem import Problem

METRES_PER_UNIT = 0.05
"""The gantry's scale (each arm has its own): an RDDL unit is 5 cm, so the paper's 10 x 10 shelf is
50 cm square and its 1 x 1 can a 3.8 cm wide, 10 cm tall can in a 5 cm footprint."""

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

HEADROOM = 0.06
"""Air between a can's top and the board above: room for the raised hand and a lifted can."""


def can_radius(size: tuple[float, float]) -> float:
    """The radius (m) of the cylinder standing in a footprint of `size` RDDL units, PAD_ROOM inside it."""
    return 0.5 * min(size) * METRES_PER_UNIT - PAD_ROOM


def make_layout(problem: Problem) -> Layout:
    """The layout of a problem: boards stacked bottom-up in instance order, cans inscribed in their footprints."""
    pitch = BOARD_THICKNESS + CAN_HEIGHT + HEADROOM
    board_tops = {shelf: BOTTOM_BOARD_TOP + i * pitch for i, shelf in enumerate(problem.shelves)}
    radii = {can: can_radius(size) for can, size in problem.can_sizes.items()}
    return Layout(problem, board_tops, radii, METRES_PER_UNIT, HEADROOM)


def pad_length(layout: Layout) -> float:
    """The pads' length (m): as long as the thinnest can is wide, so that, centred on any can's middle,
    they stay inside its footprint and never reach a neighbour behind or in front of it."""
    return 2.0 * min(layout.can_radii.values())
