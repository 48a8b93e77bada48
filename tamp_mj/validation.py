"""Checks that an instance describes a possible can_storage world, before anything runs on it."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from tamp_mj.errors import InstanceError
from tamp_mj.geometry import Rect, footprint

# Positions are compared with this slack so that cans written side by side at
# touching coordinates (x = 1 and x = 2 for 1-wide cans) are not flagged.
OVERLAP_SLACK = 1e-9


def validate_fluents(
    path: Path, shelves: Sequence[str], cans: Sequence[str], values: Mapping[str, np.ndarray]
) -> None:
    """Raises InstanceError naming the fluent and the reason if the initial state is impossible."""
    for name in ("MAX_X", "MAX_Y"):
        low = name.replace("MAX", "MIN")
        if not float(values[name]) > float(values[low]):
            raise InstanceError(path, name, f"must exceed {low} ({float(values[low])}), got {float(values[name])}")
    for name in ("SIZE_X_a", "EPSILON"):
        if not float(values[name]) > 0:
            raise InstanceError(path, name, f"must be positive, got {float(values[name])}")
    for name in ("SIZE_X_c", "SIZE_Y_c"):
        for can, size in zip(cans, np.atleast_1d(values[name])):
            if not size > 0:
                raise InstanceError(path, f"{name}({can})", f"must be positive, got {float(size)}")
    bounds = Rect(float(values["MIN_X"]), float(values["MIN_Y"]), float(values["MAX_X"]), float(values["MAX_Y"]))
    _validate_arm(path, bounds, values, cans)
    _validate_cans(path, bounds, shelves, cans, values)


def _validate_arm(path: Path, bounds: Rect, values: Mapping[str, np.ndarray], cans: Sequence[str]) -> None:
    working = np.atleast_1d(values["working-shelf"])
    if working.sum() != 1:
        raise InstanceError(path, "working-shelf", f"exactly one shelf must be the working shelf, got {int(working.sum())}")
    x, width = float(values["x_position_a"]), float(values["SIZE_X_a"])
    if x < bounds.x0 or x + width > bounds.x1:
        raise InstanceError(path, "x_position_a", f"the arm [{x}, {x + width}] leaves the shelves' x range [{bounds.x0}, {bounds.x1}]")
    safe = float(values["SAFE_POSITION_Y"])
    deepest_can = max(np.atleast_1d(values["SIZE_Y_c"]), default=0.0)
    if safe + float(values["EPSILON"]) + deepest_can >= bounds.y0:
        raise InstanceError(
            path, "SAFE_POSITION_Y",
            f"{safe} is too close to the shelves: a can held in the safe position would reach onto them (MIN_Y = {bounds.y0})",
        )
    y = float(values["y_position_a"])
    if not (y == safe or bounds.y0 <= y <= bounds.y1):
        raise InstanceError(path, "y_position_a", f"must be SAFE_POSITION_Y ({safe}) or within [{bounds.y0}, {bounds.y1}], got {y}")
    if np.atleast_1d(values["holding"]).any():
        raise InstanceError(path, "holding", "an instance starts with the arm free")


def _validate_cans(
    path: Path, bounds: Rect, shelves: Sequence[str], cans: Sequence[str], values: Mapping[str, np.ndarray]
) -> None:
    if not cans:
        raise InstanceError(path, "objects", "an instance needs at least one can")
    on_shelf = np.asarray(values["on-shelf"], dtype=bool).reshape(len(cans), len(shelves))
    rects: dict[str, Rect] = {}
    for i, can in enumerate(cans):
        places = [s for s, on in zip(shelves, on_shelf[i]) if on]
        if len(places) != 1:
            where = "no shelf" if not places else f"{len(places)} shelves ({', '.join(places)})"
            raise InstanceError(path, f"on-shelf({can}, ?s)", f"a can stands on exactly one shelf, {can} is on {where}")
        rect = footprint(
            float(np.atleast_1d(values["x_position_c"])[i]), float(np.atleast_1d(values["y_position_c"])[i]),
            float(np.atleast_1d(values["SIZE_X_c"])[i]), float(np.atleast_1d(values["SIZE_Y_c"])[i]),
        )
        if not rect.inside(bounds):
            raise InstanceError(
                path, f"x_position_c({can})",
                f"{can} occupies [{rect.x0}, {rect.x1}] x [{rect.y0}, {rect.y1}], outside shelf {places[0]} "
                f"[{bounds.x0}, {bounds.x1}] x [{bounds.y0}, {bounds.y1}]",
            )
        for other, other_rect in rects.items():
            j = cans.index(other)
            shrunk = Rect(rect.x0 + OVERLAP_SLACK, rect.y0 + OVERLAP_SLACK, rect.x1 - OVERLAP_SLACK, rect.y1 - OVERLAP_SLACK)
            if on_shelf[j, shelves.index(places[0])] and shrunk.overlaps(other_rect):
                raise InstanceError(path, f"x_position_c({can})", f"{can} overlaps {other} on shelf {places[0]}")
        rects[can] = rect
