"""Checks that an instance, or any state set later, describes a possible can_storage world."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Iterator, Mapping, Sequence

import numpy as np

from tamp_mj.errors import InstanceError, StateError
from tamp_mj.geometry import INSIDE_TOLERANCE, Rect, footprint
from tamp_mj.symbolic_state import SymbolicState

if TYPE_CHECKING:
    from tamp_mj.problem import Problem

# Positions are compared with this slack so that cans written side by side at
# touching coordinates (x = 1 and x = 2 for 1-wide cans) are not flagged.
OVERLAP_SLACK = 1e-9

MAX_HORIZON = 100_000
"""The longest horizon an instance may have. pyRDDLGym's environment allocates a history of every
grounded state fluent for each step of the horizon up front (8 bytes each), so a horizon of 10^9 asks
for tens of GiB before the first step; 100,000 steps is 500 times the paper's 200, costs about 80 MB
for 100 grounded fluents, and is the longest plan JaxPlan's `horizon` option accepts."""

Violation = tuple[str, str]
"""A broken rule: the fluent that breaks it and the reason."""


def validate_fluents(
    path: Path, shelves: Sequence[str], cans: Sequence[str], values: Mapping[str, np.ndarray]
) -> None:
    """Raises InstanceError naming the fluent and the reason if the non-fluents or the initial state's
    arrays are impossible; the state's own rules are `state_violations`, run once the state is read."""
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
    safe, min_y = float(values["SAFE_POSITION_Y"]), float(values["MIN_Y"])
    deepest_can = max(np.atleast_1d(values["SIZE_Y_c"]), default=0.0)
    if not safe + float(values["EPSILON"]) + deepest_can < min_y:
        raise InstanceError(
            path, "SAFE_POSITION_Y",
            f"{safe} is too close to the shelves: a can held in the safe position would reach onto them (MIN_Y = {min_y})",
        )
    working = np.atleast_1d(values["working-shelf"])
    if working.sum() != 1:
        raise InstanceError(path, "working-shelf", f"exactly one shelf must be the working shelf, got {int(working.sum())}")
    if np.atleast_1d(values["holding"]).any():
        raise InstanceError(path, "holding", "an instance starts with the arm free")
    if not cans:
        raise InstanceError(path, "objects", "an instance needs at least one can")
    on_shelf = np.asarray(values["on-shelf"], dtype=bool).reshape(len(cans), len(shelves))
    for i, can in enumerate(cans):
        places = [s for s, on in zip(shelves, on_shelf[i]) if on]
        if len(places) != 1:
            where = "no shelf" if not places else f"{len(places)} shelves ({', '.join(places)})"
            raise InstanceError(path, f"on-shelf({can}, ?s)", f"a can stands on exactly one shelf, {can} is on {where}")


def check_state(problem: "Problem", state: SymbolicState) -> None:
    """StateError naming the first fluent of `state` that breaks a rule of the problem's world, and why."""
    if not isinstance(state, SymbolicState):
        raise StateError(f"state: must be a SymbolicState, got {type(state).__name__}")
    violation = next(state_violations(problem, state), None)
    if violation is not None:
        fluent, reason = violation
        raise StateError(f"{fluent}: {reason}")


def state_violations(problem: "Problem", state: SymbolicState) -> Iterator[Violation]:
    """Each rule `state` breaks, as (fluent, reason): the rules every instance and every state set later obey."""
    shelves = problem.shelves
    if state.working_shelf not in shelves:
        yield "working-shelf", f"{state.working_shelf!r} is not a shelf of this instance ({', '.join(shelves)})"
        return
    if state.held_can is not None and state.held_can not in problem.cans:
        yield "holding", f"{state.held_can!r} is not a can of this instance ({', '.join(problem.cans)})"
        return
    if set(state.cans) != set(problem.cans):
        yield "objects", f"the state's cans ({', '.join(sorted(state.cans))}) are not the instance's ({', '.join(problem.cans)})"
        return
    yield from _arm_violations(problem, state)
    yield from _can_violations(problem, state)


def _arm_violations(problem: "Problem", state: SymbolicState) -> Iterator[Violation]:
    bounds, width, safe = problem.bounds, problem.arm_width, problem.safe_y
    for fluent, value in (("x_position_a", state.arm_x), ("y_position_a", state.arm_y)):
        if not _finite(value):
            yield fluent, f"must be a finite number, got {value!r}"
            return
    x, y, tol = state.arm_x, state.arm_y, INSIDE_TOLERANCE
    if x < bounds.x0 - tol or x + width > bounds.x1 + tol:
        yield "x_position_a", f"the arm [{x}, {x + width}] leaves the shelves' x range [{bounds.x0}, {bounds.x1}]"
    if not (y == safe or bounds.y0 - tol <= y <= bounds.y1 + tol):
        yield "y_position_a", f"must be SAFE_POSITION_Y ({safe}) or within [{bounds.y0}, {bounds.y1}], got {y}"


def _can_violations(problem: "Problem", state: SymbolicState) -> Iterator[Violation]:
    bounds, rects = problem.bounds, {}
    for can in problem.cans:
        place = state.cans[can]
        held = can == state.held_can
        for fluent, value in ((f"x_position_c({can})", place.x), (f"y_position_c({can})", place.y)):
            if not _finite(value):
                yield fluent, f"must be a finite number, got {value!r}"
                return
        if held and place.shelf is not None:
            yield f"on-shelf({can}, {place.shelf})", f"{can} is held, and a held can is on no shelf"
            continue
        if held:
            continue
        if place.shelf not in problem.shelves:
            where = "no shelf" if place.shelf is None else f"{place.shelf!r}, which is not a shelf of this instance"
            yield f"on-shelf({can}, ?s)", f"a can that is not held stands on exactly one shelf, {can} is on {where}"
            continue
        size_x, size_y = problem.can_sizes[can]
        rect = footprint(place.x, place.y, size_x, size_y)
        if not rect.inside(bounds):
            yield (
                f"x_position_c({can})",
                f"{can} occupies [{rect.x0}, {rect.x1}] x [{rect.y0}, {rect.y1}], outside shelf {place.shelf} "
                f"[{bounds.x0}, {bounds.x1}] x [{bounds.y0}, {bounds.y1}]",
            )
        shrunk = Rect(rect.x0 + OVERLAP_SLACK, rect.y0 + OVERLAP_SLACK, rect.x1 - OVERLAP_SLACK, rect.y1 - OVERLAP_SLACK)
        for other, (other_shelf, other_rect) in rects.items():
            if other_shelf == place.shelf and shrunk.overlaps(other_rect):
                yield f"x_position_c({can})", f"{can} overlaps {other} on shelf {place.shelf}"
        rects[can] = (place.shelf, rect)


def _finite(value: object) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and math.isfinite(float(value))
