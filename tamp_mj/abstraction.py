"""The map between physics and the symbolic state: fluents read from MuJoCo through the scene's arm, and fluents of a state."""

from __future__ import annotations

import math

import mujoco

from tamp_mj.errors import StateError
from tamp_mj.layout import CAN_HEIGHT
from tamp_mj.problem import Problem
from tamp_mj.scene import Scene
from tamp_mj.symbolic_state import CanState, SymbolicState

FluentValues = dict[str, "bool | float"]
"""Grounded fluents in RDDL's notation ('on-shelf(c0, s1)', 'x_position_a') to their values."""

POSITION_TOLERANCE = 0.1
"""RDDL units (5 mm) within which a physical position agrees with a predicted one. The arm settles to
well under 1 mm; a can shifts by a millimetre or two when the pads centre it, close on it or let go.
A nudge, a slip or a collision moves things by far more."""

SUPPORT_TOLERANCE = 0.0015
"""Metres between a can's bottom and a board's top for the can to rest on it: contact penetration is
a fraction of a millimetre, while a carried can is LIFT (5 mm) above its board."""

UPRIGHT_TOLERANCE = math.radians(5.0)
"""Largest tilt of a can's axis from vertical that still counts as standing: a can on a board tilts by
far less than a degree, one that has been knocked over by tens of degrees."""

HEIGHT_TOLERANCE = 0.01
"""Metres between the arm's height and a board's top for that shelf to be the working shelf: more than
LIFT, which the arm adds while carrying, and far less than the 18 cm between boards."""


SAFE_MARGIN = POSITION_TOLERANCE
"""RDDL units the tip must stand in front of the shelves' front edge to read as the safe position:
extend-to-shelf puts the tip exactly on the edge, which the domain counts as on the shelf, and a
physical tip settles a fraction of a millimetre either side of it. This reading agrees with the
domain's (Problem.in_safe_position, halfway to SAFE_POSITION_Y) for every tip within
POSITION_TOLERANCE of a valid one: physics needs cans of MIN_CAN_SIDE (0.44 units) or more, and
validation keeps SAFE_POSITION_Y over EPSILON plus the deepest can in front of MIN_Y."""


def fluent_values(problem: Problem, state: SymbolicState) -> FluentValues:
    """The state's grounded fluents, and the safe-position flag the domain derives from them."""
    values: FluentValues = {
        "x_position_a": state.arm_x,
        "y_position_a": state.arm_y,
        "safe-position": problem.in_safe_position(state.arm_y),
    }
    for shelf in problem.shelves:
        values[f"working-shelf({shelf})"] = state.working_shelf == shelf
    for can in problem.cans:
        values[f"holding({can})"] = state.held_can == can
        for shelf in problem.shelves:
            values[f"on-shelf({can}, {shelf})"] = state.cans[can].shelf == shelf
        values[f"x_position_c({can})"] = state.cans[can].x
        values[f"y_position_c({can})"] = state.cans[can].y
    return values


def read_fluents(scene: Scene, data: mujoco.MjData) -> FluentValues:
    """The fluents that the physical state shows, by the same names as fluent_values."""
    problem, layout = scene.problem, scene.layout
    touching = contact_pairs(data)
    arm = scene.rig.pose(data)
    values: FluentValues = {
        "x_position_a": arm.x,
        "y_position_a": arm.y,
        "safe-position": arm.y < problem.bounds.y0 - SAFE_MARGIN,
    }
    for shelf in problem.shelves:
        values[f"working-shelf({shelf})"] = abs(arm.board - layout.board_tops[shelf]) <= HEIGHT_TOLERANCE
    for can in problem.cans:
        geom, body = scene.can_geoms[can], scene.can_bodies[can]
        grips = scene.rig.grips(geom, touching)
        values[f"holding({can})"] = grips and bool(data.eq_active[scene.welds[can]])
        for shelf in problem.shelves:
            values[f"on-shelf({can}, {shelf})"] = _rests_on(scene, data, can, shelf, touching)
        size_x, size_y = problem.can_sizes[can]
        centre = data.xpos[body]
        values[f"x_position_c({can})"] = layout.units_x(float(centre[0])) - 0.5 * size_x
        values[f"y_position_c({can})"] = layout.units_y(float(centre[1])) - 0.5 * size_y
    return values


def read_state(scene: Scene, data: mujoco.MjData) -> SymbolicState:
    """The symbolic state that physics is in; StateError if it is in none (a fallen can, no working shelf)."""
    return state_of(scene.problem, read_fluents(scene, data))


def state_of(problem: Problem, values: FluentValues) -> SymbolicState:
    """The symbolic state with these fluent values; StateError if they describe none."""
    working = [s for s in problem.shelves if values[f"working-shelf({s})"]]
    if len(working) != 1:
        raise StateError(f"working-shelf: the arm's height matches {len(working)} shelves, not one")
    held = [c for c in problem.cans if values[f"holding({c})"]]
    if len(held) > 1:
        raise StateError(f"holding: physics holds {held} at once")
    cans = {}
    for can in problem.cans:
        places = [s for s in problem.shelves if values[f"on-shelf({can}, {s})"]]
        if (can in held) == bool(places) or len(places) > 1:
            where = "held and on a shelf" if places else "neither held nor standing on a shelf"
            raise StateError(f"on-shelf({can}, ?s): {can} is {where}")
        cans[can] = CanState(places[0] if places else None, float(values[f"x_position_c({can})"]), float(values[f"y_position_c({can})"]))
    return SymbolicState(
        float(values["x_position_a"]), float(values["y_position_a"]), working[0], held[0] if held else None, cans
    )


def is_upright(data: mujoco.MjData, body: int) -> bool:
    """Whether a body's z axis is within UPRIGHT_TOLERANCE of vertical."""
    return float(data.xmat[body][8]) >= math.cos(UPRIGHT_TOLERANCE)


def _rests_on(scene: Scene, data: mujoco.MjData, can: str, shelf: str, touching: set[frozenset[int]]) -> bool:
    """Support: upright, touching the board, its bottom at the board's top and its centre over the board."""
    body = scene.can_bodies[can]
    x, y, z = (float(v) for v in data.xpos[body])
    layout = scene.layout
    bottom = z - 0.5 * CAN_HEIGHT
    over_board = abs(x) <= 0.5 * layout.shelf_width and 0.0 <= y <= layout.shelf_depth
    return (
        frozenset((scene.can_geoms[can], scene.board_geoms[shelf])) in touching
        and is_upright(data, body)
        and abs(bottom - layout.board_tops[shelf]) <= SUPPORT_TOLERANCE
        and over_board
    )


def contact_pairs(data: mujoco.MjData) -> set[frozenset[int]]:
    """The pairs of geoms in contact."""
    return {frozenset((int(a), int(b))) for a, b in data.contact.geom[: data.ncon]}

