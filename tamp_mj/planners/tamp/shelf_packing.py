"""Whether the cans still to come fit on a shelf, each carried straight in from its front: the can_storage heuristic's look-ahead.

In can_storage the arm enters a shelf at its front edge and cannot pass a can in its
way, across or in depth: a can is put down at the end of a free column, no deeper than
the first can in that column. Filling a shelf's front first can therefore leave room that
no can still to come can reach. `fits` packs the cans to come one by one, the widest
first, each as deep as its column lets it go and flush against a side where one is at
hand; where it finds no column for one of them, the shelf needs a can moved out of the
way first. It is a greedy test: a cleverer order of placements may fit where it does not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tamp_mj.geometry import Rect

# Edges closer than this (RDDL units) touch without overlapping.
TOUCH = 1e-9


@dataclass(frozen=True)
class ShelfGeometry:
    """A shelf's bounds, the arm's width and how far ahead of the arm's tip a held can may sit (RDDL units)."""

    bounds: Rect
    arm_width: float
    reach: float


def fits(shelf: ShelfGeometry, placed: np.ndarray, coming: np.ndarray,
         held: tuple[float, float, float] | None = None) -> bool:
    """Whether every can of `coming` (rows of width, depth) can be put down in turn beside the `placed` ones (rows of
    x, y, width, depth; x and y the corner nearest the shelf's origin), after the `held` can (width, depth, how far
    ahead of the arm's tip it sits) if one is held.

    The held can enters the shelf that far ahead of the tip, so it needs that much more free
    depth in its column; one still to come may be picked up where it fits (`deepest_spot`)."""
    boxes = np.asarray(placed, dtype=float).reshape(-1, 4)
    coming = np.asarray(coming, dtype=float).reshape(-1, 2)
    order = np.lexsort((-coming[:, 1], -coming[:, 0]))
    cans = ([(held[0], held[1], held[2])] if held is not None else []) + [(w, d, None) for w, d in coming[order]]
    for width, depth, ahead in cans:
        spot = deepest_spot(shelf, boxes, width, depth, ahead)
        if spot is None:
            return False
        boxes = np.vstack([boxes, [spot[0], spot[1], width, depth]])
    return True


def deepest_spot(shelf: ShelfGeometry, boxes: np.ndarray, width: float, depth: float,
                 ahead: float | None = None) -> tuple[float, float] | None:
    """Where a can of `width` x `depth`, carried `ahead` of the arm's tip, goes deepest among `boxes`, straight in:
    (x, y), the leftmost of the deepest; None where no column lets it in.

    A can not yet picked up (`ahead` None) may still be picked up anywhere from its front edge
    to `reach` behind it: it is taken as entering at the front edge and as sitting `reach`
    ahead where only the arm's path is in the way, whichever lets it in (a relaxation)."""
    bounds = shelf.bounds
    # Left edges worth trying: the shelf's sides and flush against every placed can.
    xs = np.concatenate([[bounds.x0, bounds.x1 - width], boxes[:, 0] + boxes[:, 2], boxes[:, 0] - width])
    # The arm holds the can centred under it, and must stay on the shelf too.
    arm = xs + 0.5 * (width - shelf.arm_width)
    inside = ((xs >= bounds.x0 - TOUCH) & (xs + width <= bounds.x1 + TOUCH)
              & (arm >= bounds.x0 - TOUCH) & (arm + shelf.arm_width <= bounds.x1 + TOUCH))
    xs, arm = xs[inside], arm[inside]
    if not len(xs):
        return None
    left, right = boxes[None, :, 0], boxes[None, :, 0] + boxes[None, :, 2]
    front = boxes[None, :, 1]
    in_column = (xs[:, None] < right - TOUCH) & (left < xs[:, None] + width - TOUCH)
    in_arm_path = (arm[:, None] < right - TOUCH) & (left < arm[:, None] + shelf.arm_width - TOUCH)
    # A can in the column stops the carried can at its front; one only in the arm's path stops the
    # arm's tip there, with the carried can at most `reach` ahead of it.
    lead = shelf.reach if ahead is None else ahead
    stop = np.minimum(np.where(in_column, front - depth, np.inf), np.where(in_arm_path, front + lead, np.inf))
    deepest = np.minimum(stop.min(axis=1, initial=np.inf), bounds.y1 - depth)
    best = np.lexsort((xs, -deepest))[0]
    if deepest[best] < bounds.y0 + (ahead or 0.0) - TOUCH:
        return None
    return float(xs[best]), float(deepest[best])
