"""Grounded can_storage actions, as pyRDDLGym names them, and how to read them back."""

from __future__ import annotations

from typing import Mapping

from pyRDDLGym.core.compiler.model import RDDLPlanningModel

Action = dict[str, bool | float]
"""One step of a plan: grounded action names ('pick-up___c0', 'move_x') to values."""

BOOLEAN_ACTIONS = ("extend-to-shelf", "retract-off-shelf", "pick-up", "put-down", "change-shelf")
MOVE_ACTIONS = ("move_x", "move_y")

# The intermediate fluent of the domain that says whether each boolean action applies.
CONDITIONS = {
    "extend-to-shelf": "extend-conditions",
    "retract-off-shelf": "retract-conditions",
    "pick-up": "pick-up-conditions",
    "put-down": "put-down-conditions",
    "change-shelf": "change-shelf-conditions",
}


def move(dx: float = 0.0, dy: float = 0.0) -> Action:
    """Moves the arm by (dx, dy): first in x, then in y."""
    action: Action = {}
    if dx:
        action["move_x"] = float(dx)
    if dy:
        action["move_y"] = float(dy)
    return action


def extend() -> Action:
    """Enters the working shelf at its front edge."""
    return {"extend-to-shelf": True}


def retract() -> Action:
    """Returns to the safe position."""
    return {"retract-off-shelf": True}


def pick_up(can: str) -> Action:
    """Picks `can` up."""
    return {f"pick-up___{can}": True}


def put_down(can: str) -> Action:
    """Puts `can` down on the working shelf."""
    return {f"put-down___{can}": True}


def change_shelf(source: str, target: str) -> Action:
    """Moves the arm, in the safe position, from shelf `source` to shelf `target`."""
    return {f"change-shelf___{source}__{target}": True}


def split(name: str) -> tuple[str, list[str]]:
    """The lifted name and the objects of a grounded action name."""
    if "___" not in name:
        return name, []
    return RDDLPlanningModel.parse_grounded(name)


def boolean_parts(action: Mapping[str, bool | float]) -> list[str]:
    """The grounded boolean actions that are true in a step."""
    return [name for name, value in action.items() if split(name)[0] in BOOLEAN_ACTIONS and bool(value)]


def describe(action: Mapping[str, bool | float]) -> str:
    """A short human-readable form of a step, in RDDL's notation: 'pick-up(c0)', 'move(2, 0)'."""
    parts = []
    for name in boolean_parts(action):
        lifted, objects = split(name)
        parts.append(f"{lifted}({', '.join(objects)})" if objects else lifted)
    dx, dy = float(action.get("move_x", 0.0)), float(action.get("move_y", 0.0))
    if dx or dy:
        parts.append(f"move({dx:g}, {dy:g})")
    return " + ".join(parts) if parts else "noop"
