"""The reference planner: a constructive plan that consolidates every can, checked step by step by pyRDDLGym."""

from __future__ import annotations

import time

import numpy as np

from tamp_mj import actions as A
from tamp_mj.actions import Action
from tamp_mj.errors import PlanningError, PreconditionError
from tamp_mj.geometry import Rect, footprint
from tamp_mj.planners.base import PlanResult
from tamp_mj.planners.options import REPLAN, OptionSchema
from tamp_mj.problem import Problem, load_problem
from tamp_mj.simulator import Simulator
from tamp_mj.symbolic_state import SymbolicState

# Candidate places for a can on the target shelf lie on this grid (RDDL units):
# fine enough to fill a 10 x 10 shelf densely, coarse enough to search quickly.
PLACEMENT_STEP = 0.5

# The domain lets cans touch, but a physical gripper needs room for its finger
# pads beside a can: a placed can keeps this gap to its neighbours.
PLACEMENT_CLEARANCE = 0.5

# In the stochastic domain a move lands within about one unit of its aim, so
# exact alignment never happens: a pose is accepted if the arm's centre line
# crosses the can away from its edges by this fraction of the can's width.
TOLERANT_MARGIN = 0.2


class _PlanBuilder:
    """Emits actions one at a time into a strict simulator, so every step is known to apply."""

    def __init__(self, simulator: Simulator, tolerant: bool) -> None:
        self.simulator = simulator
        self.problem = simulator.problem
        self.tolerant = tolerant
        self.actions: list[Action] = []

    @property
    def state(self) -> SymbolicState:
        """The state the plan so far leads to."""
        return self.simulator.state

    def do(self, action: Action) -> None:
        """Appends `action`; PlanningError if it would not apply."""
        try:
            self.simulator.step(action, strict=True)
        except PreconditionError as error:
            raise PlanningError(f"reference planner: step {len(self.actions)} {error.action}: {error.reason}") from error
        self.actions.append(action)

    def attempt(self, action: Action) -> bool:
        """Does `action` if it applies; otherwise changes nothing and says so."""
        try:
            self.do(action)
        except PlanningError:
            return False
        return True

    def to_safe_position(self) -> None:
        """Retracts the arm unless it is already off the shelves."""
        if self.state.arm_y >= self.problem.bounds.y0:
            self.do(A.retract())

    def to_shelf(self, shelf: str) -> None:
        """Brings the arm, off the shelves, in front of `shelf`."""
        self.to_safe_position()
        if self.state.working_shelf != shelf:
            self.do(A.change_shelf(self.state.working_shelf, shelf))

    def align(self, arm_x: float) -> None:
        """Moves the arm in x while it is off the shelves, where nothing is in the way."""
        dx = arm_x - self.state.arm_x
        if abs(dx) > 1e-12:
            self.do(A.move(dx=dx))

    def on_shelf(self, shelf: str) -> bool:
        """Whether the arm is already extended onto `shelf`."""
        return self.state.working_shelf == shelf and self.state.arm_y >= self.problem.bounds.y0

    def in_front_of(self, can: str, arm_x: float) -> bool:
        """Whether the arm's x is good for picking `can`: exactly `arm_x`, or anywhere safely over the can when tolerant."""
        if not self.tolerant:
            return abs(self.state.arm_x - arm_x) < 1e-9
        size_x, _ = self.problem.can_sizes[can]
        centre = self.state.arm_x + 0.5 * self.problem.arm_width
        low = self.state.cans[can].x + TOLERANT_MARGIN * size_x
        return low <= centre <= self.state.cans[can].x + (1.0 - TOLERANT_MARGIN) * size_x

    def fetch(self, can: str) -> None:
        """Picks `can` up from the front and leaves the shelf with it (the tip touching it, or mid-reach when tolerant)."""
        problem, can_state = self.problem, self.state.cans[can]
        size_x, _ = problem.can_sizes[can]
        arm_x = can_state.x + 0.5 * size_x - 0.5 * problem.arm_width
        arm_x = float(np.clip(arm_x, problem.bounds.x0, problem.bounds.x1 - problem.arm_width))
        # Already on the can's shelf, in front of it (as when replanning mid-plan): go straight on.
        ahead = self.on_shelf(can_state.shelf) and self.state.arm_y <= can_state.y
        if not (ahead and self.in_front_of(can, arm_x)):
            # A tolerant planner corrects x on the shelf; the domain ignores the move if a can is in the way.
            if not (ahead and self.tolerant and self.attempt(A.move(dx=arm_x - self.state.arm_x))):
                self.to_shelf(can_state.shelf)
                if not self.in_front_of(can, arm_x):
                    self.align(arm_x)
                self.do(A.extend())
        gap = can_state.y - self.state.arm_y
        aim = 0.5 * problem.epsilon if self.tolerant else 0.0
        if gap > (problem.epsilon if self.tolerant else 1e-12):
            self.do(A.move(dy=gap - aim))
        self.do(A.pick_up(can))
        self.do(A.retract())

    def deliver(self, shelf: str) -> None:
        """Takes the held can to `shelf`, puts it at the cheapest free place, and leaves the shelf."""
        can = self.state.held_can
        place = None
        if self.on_shelf(shelf):  # replanning mid-plan: try the column the arm is in
            place = self._placement(can, shelf, self.state.arm_y, [self.state.arm_x])
        if place is None:
            self.to_shelf(shelf)
            bounds = self.problem.bounds
            place = self._placement(can, shelf, bounds.y0, _grid(bounds.x0, bounds.x1 - self.problem.arm_width, self.state.arm_x))
            if place is None:
                raise PlanningError(f"reference planner: no free place for {can} on shelf {shelf}")
            self.align(place[0])
            self.do(A.extend())
        if place[1] > 1e-12:
            self.do(A.move(dy=place[1]))
        self.do(A.put_down(can))

    def _placement(self, can: str, shelf: str, tip_y: float, columns: list[float]) -> tuple[float, float] | None:
        """The arm's x and how far to advance from `tip_y` for the cheapest free place with a clear path."""
        problem, state = self.problem, self.state
        bounds, width = problem.bounds, problem.arm_width
        size_x, size_y = problem.can_sizes[can]
        offset_x = state.cans[can].x - state.arm_x  # the held can's place relative to the tip
        offset_y = state.cans[can].y - state.arm_y
        others = [problem.can_rect(c, state) for c in state.cans_on(shelf)]
        best: tuple[tuple[float, ...], float, float] | None = None
        for arm_x in columns:
            can_x = arm_x + offset_x
            for depth in _grid(0.0, bounds.y1 - tip_y, 0.0):
                can_y = tip_y + offset_y + depth
                spot = footprint(can_x, can_y, size_x, size_y)
                if not spot.inside(bounds):
                    break
                gap = PLACEMENT_CLEARANCE
                swept = (
                    Rect(can_x - gap, tip_y + offset_y, can_x + size_x + gap, can_y + size_y + gap),
                    Rect(arm_x, bounds.y0, arm_x + width, tip_y + depth),
                )
                if any(r.overlaps(o) for r in swept for o in others):
                    break  # deeper places in this column are behind the same obstacle
                cost = (abs(arm_x - state.arm_x) > 1e-12, depth > 1e-12, abs(arm_x - state.arm_x), depth)
                if best is None or cost < best[0]:
                    best = (cost, arm_x, depth)
        return None if best is None else (best[1], best[2])


def _grid(low: float, high: float, first: float) -> list[float]:
    """`first` (if within range), then the grid points of [low, high]."""
    points = list(np.arange(low, high + 1e-9, PLACEMENT_STEP))
    if low - 1e-9 <= first <= high + 1e-9:
        points.insert(0, first)
    return [float(p) for p in points]


def _plan_to(simulator: Simulator, start: SymbolicState, target: str, tolerant: bool) -> list[Action]:
    """A plan that gathers every can on `target`, front-most can of each shelf first."""
    simulator.set_state(start)
    builder = _PlanBuilder(simulator, tolerant)
    if builder.state.held_can is not None:
        builder.deliver(target)
    while True:
        state = builder.state
        pending = [c for c, s in state.cans.items() if s.shelf != target]
        if not pending:
            return builder.actions
        # Emptying the current shelf first saves shelf changes; the front-most
        # can of a shelf never has another can between it and the arm.
        here = [c for c in pending if state.cans[c].shelf == state.working_shelf] or pending
        shelf = state.cans[here[0]].shelf
        can = min((c for c in here if state.cans[c].shelf == shelf), key=lambda c: (state.cans[c].y, state.cans[c].x))
        builder.fetch(can)
        builder.deliver(target)


def reference_plan(problem: Problem, state: SymbolicState | None = None) -> list[Action]:
    """The shortest constructive plan over all target shelves, from `state` (default: the initial state).

    For a stochastic problem the plan is made in the deterministic domain but accepts any pose from
    which the next grasp works, so that replanning after every noisy step makes progress.
    """
    deterministic = load_problem(problem.instance_path, "deterministic") if problem.stochastic else problem
    start = state if state is not None else problem.initial
    simulator = Simulator(deterministic)
    plans, errors = [], []
    for target in deterministic.shelves:
        try:
            plans.append(_plan_to(simulator, start, target, tolerant=problem.stochastic))
        except PlanningError as error:
            errors.append(f"{target}: {error}")
    if not plans:
        raise PlanningError(f"{problem.instance_path}: no target shelf works: " + "; ".join(errors))
    return min(plans, key=len)


# run.py passes replan=K to every planner; the reference planner needs no other option.
OPTIONS = OptionSchema("reference", {"replan": REPLAN})


@OPTIONS.planner
def plan_reference(problem: Problem, state: SymbolicState | None, seed: int, options: dict) -> PlanResult:
    """The reference planner behind the common planner signature; the seed is unused, it is exact."""
    started = time.perf_counter()
    actions = reference_plan(problem, state)
    return PlanResult("reference", actions, time.perf_counter() - started)
