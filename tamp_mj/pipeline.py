"""A concurrent step as a pipeline of one-primitive parts, and the state after each part as the concurrent domain predicts it.

rddl/domain_concurrent*.rddl apply the actions of a step in the fixed order PIPELINE, each to the
state the previous one left and under the rules of the one-primitive-per-step domain; the domain
keeps the state after each part in intermediate fluents, which this module reads back.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping

import numpy as np

from tamp_mj.actions import Action, split
from tamp_mj.problem import Problem
from tamp_mj.simulator import CONCURRENT_MARKER, Transition
from tamp_mj.symbolic_state import CanState, SymbolicState

PIPELINE = ("retract-off-shelf", "change-shelf", "move_x", "extend-to-shelf", "move_y", "put-down", "pick-up")
"""The order in which a concurrent step applies its actions."""

# The intermediate fluent of the concurrent domain that says whether each part applied.
_APPLIED = {
    "retract-off-shelf": "retract-conditions",
    "change-shelf": "change-shelf-conditions",
    "extend-to-shelf": "extend-conditions",
    "put-down": "put-down-conditions",
    "pick-up": "pick-up-conditions",
}


@dataclass(frozen=True)
class Part:
    """One primitive of a concurrent step: the state it starts from, and what the domain predicts it does."""

    action: Action
    before: SymbolicState
    transition: Transition


def is_concurrent(problem: Problem) -> bool:
    """Whether the problem's domain applies several actions per step as a pipeline."""
    return CONCURRENT_MARKER in problem.model.interm_fluents


def parts(action: Mapping[str, bool | float]) -> list[Action]:
    """The step's actions as one-primitive steps, in pipeline order (true booleans and nonzero moves)."""
    ordered = []
    for kind in PIPELINE:
        for name, value in action.items():
            if split(name)[0] != kind:
                continue
            if kind.startswith("move_"):
                if float(value) != 0.0:
                    ordered.append({name: float(value)})
            elif bool(value):
                ordered.append({name: True})
    return ordered


def predicted_parts(problem: Problem, before: SymbolicState, action: Mapping[str, bool | float], step: Transition) -> list[Part]:
    """Each part of a concurrent step with the state the domain predicts after it, read from the step's fluents."""
    fluents = step.fluents
    after_kind = _stage_states(problem, before, fluents, step.state)
    result, state = [], before
    todo = parts(action)
    for i, part in enumerate(todo):
        (name,) = part
        lifted, objects = split(name)
        applied = _applied(problem.model, lifted, objects, fluents)
        # Of the parts of one kind at most one applies; the others leave the state as it was.
        reached = after_kind[lifted] if applied else state
        last = i == len(todo) - 1
        transition = Transition(
            state=reached,
            reward=step.reward if last else 0.0,
            goal_reached=step.goal_reached if last else False,
            applied=applied,
            fluents=fluents,
        )
        result.append(Part(part, state, transition))
        state = reached
    return result


def unapplied_parts(action: Mapping[str, bool | float], fluents: Mapping[str, np.ndarray], model) -> list[str]:
    """The parts of a concurrent step that did not apply (their conditions failed, or the move was blocked)."""
    failed = []
    for part in parts(action):
        (name,) = part
        lifted, objects = split(name)
        if not _applied(model, lifted, objects, fluents):
            failed.append(_APPLIED.get(lifted, f"break_{lifted[-1]}") + (f"({', '.join(objects)})" if objects else ""))
    return failed


def _applied(model, lifted: str, objects: list[str], fluents: Mapping[str, np.ndarray]) -> bool:
    if lifted in _APPLIED:
        value = np.asarray(fluents[_APPLIED[lifted]])
        if objects:
            value = value[tuple(model.object_indices(objects))]
        return bool(value)
    # A move applied unless the domain blocked it.
    return not bool(fluents[f"break_{lifted[-1]}"])


def _stage_states(problem: Problem, before: SymbolicState, fluents, final: SymbolicState) -> dict[str, SymbolicState]:
    """The state after each kind of part, built from the concurrent domain's intermediate fluents."""
    cans = problem.cans

    def cans_at(xs, ys, on_shelf=None, holding=None) -> dict[str, CanState]:
        result = {}
        for i, can in enumerate(cans):
            if on_shelf is None:
                shelf = before.cans[can].shelf
            else:
                row = np.asarray(on_shelf)[i]
                shelf = problem.shelves[int(np.argmax(row))] if row.any() else None
            result[can] = CanState(shelf, float(np.asarray(xs)[i]), float(np.asarray(ys)[i]))
        return result

    x_before = [before.cans[c].x for c in cans]
    working = np.asarray(fluents["working-shelf-changed"])
    shelf = problem.shelves[int(np.argmax(working))]
    retracted = replace(before, arm_y=float(fluents["y_arm_retracted"]),
                        cans=cans_at(x_before, fluents["y_can_retracted"]))
    changed = replace(retracted, working_shelf=shelf)
    moved_x = replace(changed, arm_x=float(fluents["x_arm_next"]),
                      cans=cans_at(fluents["x_can_moved"], fluents["y_can_retracted"]))
    extended = replace(moved_x, arm_y=float(fluents["y_arm_extended"]),
                       cans=cans_at(fluents["x_can_moved"], fluents["y_can_extended"]))
    moved_y = replace(extended, arm_y=float(fluents["y_arm_next"]),
                      cans=cans_at(fluents["x_can_moved"], fluents["y_can_moved"]))
    holding = np.asarray(fluents["holding-after-put-down"])
    put_down = replace(moved_y, held_can=cans[int(np.argmax(holding))] if holding.any() else None,
                       cans=cans_at(fluents["x_can_moved"], fluents["y_can_moved"], fluents["on-shelf-after-put-down"]))
    return {
        "retract-off-shelf": retracted,
        "change-shelf": changed,
        "move_x": moved_x,
        "extend-to-shelf": extended,
        "move_y": moved_y,
        "put-down": put_down,
        "pick-up": final,
    }
