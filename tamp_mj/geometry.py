"""Footprints on a shelf seen from above, and the overlap test the domain uses."""

from __future__ import annotations

from dataclasses import dataclass

# Sums of RDDL positions drift by a few ulps (5.21 - 10.21 + 5 != 0); a
# footprint that leaves its bounds by less than this is still inside.
INSIDE_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Rect:
    """An axis-aligned footprint [x0, x1] x [y0, y1] in RDDL units."""

    x0: float
    y0: float
    x1: float
    y1: float

    def overlaps(self, other: "Rect") -> bool:
        """Whether the interiors meet; touching edges do not count, as in the domain."""
        return self.x0 < other.x1 and other.x0 < self.x1 and self.y0 < other.y1 and other.y0 < self.y1

    def inside(self, bounds: "Rect") -> bool:
        """Whether this footprint lies within `bounds`, edges included."""
        tol = INSIDE_TOLERANCE
        return (
            bounds.x0 - tol <= self.x0
            and self.x1 <= bounds.x1 + tol
            and bounds.y0 - tol <= self.y0
            and self.y1 <= bounds.y1 + tol
        )


def footprint(x: float, y: float, size_x: float, size_y: float) -> Rect:
    """The footprint of an object whose left/front corner is (x, y)."""
    return Rect(x, y, x + size_x, y + size_y)
