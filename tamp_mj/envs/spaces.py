"""Gymnasium spaces read off a problem's RDDL model: observations from the state fluents, actions from the action fluents.

Nothing here names a can_storage fluent: a domain with other fluents (the concurrent domain, a
variant) gets spaces of its own shape from the same code.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
from gymnasium import spaces

from tamp_mj.abstraction import FluentValues
from tamp_mj.actions import Action
from tamp_mj.episode import rddl_name
from tamp_mj.errors import PreconditionError, UsageError
from tamp_mj.problem import Problem

POSITION_MARGIN = 1.0
"""RDDL units by which the observation's bounds on a real fluent exceed the problem's extent: a
position read back from physics may lie a fraction of a unit outside the shelf (a can in the gripper
in front of the front edge, servo noise at a boundary)."""

BOOLEAN_ENCODINGS = ("multibinary", "discrete")
"""How a step's boolean actions are encoded: a MultiBinary vector (any subset, as the domain receives
it) or a Discrete choice of one primitive (0 = the moves, i = the i-th boolean action)."""


def _real_bounds(problem: Problem) -> tuple[float, float]:
    """The interval every real state fluent of the problem lies in: the shelves' extent and the safe position."""
    b = problem.bounds
    return min(b.x0, b.y0, problem.safe_y) - POSITION_MARGIN, max(b.x1, b.y1) + POSITION_MARGIN


def move_bound(problem: Problem) -> float:
    """The largest move that can stay on a shelf: its longer side."""
    b = problem.bounds
    return float(max(b.x1 - b.x0, b.y1 - b.y0))


@dataclass(frozen=True)
class ObservationLayout:
    """The observation: every grounded state fluent, in the model's order, as one float32 vector."""

    names: tuple[str, ...]
    """The fluents, in RDDL notation ('on-shelf(c0, s1)'), in the order of the vector's entries."""
    space: spaces.Box

    def encode(self, values: FluentValues) -> np.ndarray:
        """The observation vector of these fluent values (booleans as 0/1), clipped into the space."""
        vector = np.array([float(values[name]) for name in self.names], dtype=np.float32)
        return np.clip(vector, self.space.low, self.space.high)


def observation_layout(problem: Problem) -> ObservationLayout:
    """The state fluents in the order the domain declares them, each grounded over its objects in instance order."""
    model = problem.model
    names, lows, highs = [], [], []
    real_low, real_high = _real_bounds(problem)
    for fluent in model.state_fluents:
        kind = model.variable_ranges[fluent]
        if kind == "bool":
            low, high = 0.0, 1.0
        elif kind in ("real", "int"):
            low, high = real_low, real_high
        else:
            raise UsageError(fluent, f"a state fluent of type {kind} has no observation encoding")
        for grounded in model.variable_groundings[fluent]:
            names.append(rddl_name(model, grounded))
            lows.append(low)
            highs.append(high)
    space = spaces.Box(np.array(lows, dtype=np.float32), np.array(highs, dtype=np.float32), dtype=np.float32)
    return ObservationLayout(tuple(names), space)


@dataclass(frozen=True)
class ActionLayout:
    """One step's actions as a Dict space: 'moves' (every real action) and 'booleans' or 'primitive'."""

    moves: tuple[str, ...]
    """The grounded real actions ('move_x', 'move_y'), in the order of the 'moves' vector."""
    booleans: tuple[str, ...]
    """The grounded boolean actions ('pick-up___c0'), in the order of 'booleans' (or primitive i + 1)."""
    encoding: str
    space: spaces.Dict

    def checked(self, action: object, step: int = 0) -> dict[str, np.ndarray | int]:
        """`action` as an element of the space (moves as float64, booleans as bool, primitive as int);
        PreconditionError naming the field for anything the space does not contain."""
        parts = tuple(self.space.spaces)
        if not isinstance(action, Mapping):
            raise PreconditionError(step, "action", f"must be a dict of {', '.join(parts)}, got {_shown(action)}")
        for name in parts:
            if name not in action:
                raise PreconditionError(step, name, f"missing; this space's actions have {', '.join(parts)}")
        for name in action:
            if name not in parts:
                raise PreconditionError(step, str(name), f"not a part of this space's actions, which have {', '.join(parts)}")
        element: dict[str, np.ndarray | int] = {"moves": _moves(action["moves"], self.space["moves"], self.moves, step)}
        if self.encoding == "multibinary":
            element["booleans"] = _booleans(action["booleans"], len(self.booleans), step)
        else:
            element["primitive"] = _primitive(action["primitive"], len(self.booleans) + 1, step)
        return element

    def decode(self, action: object, step: int = 0) -> Action:
        """The grounded action of a space element: the moves, and the true booleans; PreconditionError
        naming the field (see `checked`) for anything else."""
        element = self.checked(action, step)
        grounded: Action = {name: float(value) for name, value in zip(self.moves, element["moves"])}
        if self.encoding == "multibinary":
            chosen = [name for name, bit in zip(self.booleans, element["booleans"]) if bit]
        else:
            index = int(element["primitive"])
            chosen = [self.booleans[index - 1]] if index > 0 else []
        grounded.update({name: True for name in chosen})
        return grounded

    def encode(self, action: Action) -> dict:
        """The space element of a grounded action, as a plan holds it (moves absent count as 0)."""
        moves = np.array([float(action.get(name, 0.0)) for name in self.moves], dtype=np.float32)
        true = [name for name in self.booleans if bool(action.get(name, False))]
        unknown = set(action) - set(self.moves) - set(self.booleans)
        if unknown:
            raise UsageError(sorted(unknown)[0], "not an action fluent of this domain")
        if self.encoding == "multibinary":
            return {"moves": moves, "booleans": np.array([name in true for name in self.booleans], dtype=np.int8)}
        if len(true) > 1:
            raise UsageError("primitive", f"the discrete encoding takes one boolean action per step, got {true}")
        return {"moves": moves, "primitive": self.booleans.index(true[0]) + 1 if true else 0}


def action_layout(problem: Problem, encoding: str = "multibinary") -> ActionLayout:
    """The action fluents in the order the domain declares them; the moves bounded by the shelf's longer side."""
    if encoding not in BOOLEAN_ENCODINGS:
        raise UsageError("booleans", f"must be one of {', '.join(BOOLEAN_ENCODINGS)}, got {encoding!r}")
    model = problem.model
    moves, booleans = [], []
    for fluent in model.action_fluents:
        kind = model.variable_ranges[fluent]
        if kind not in ("bool", "real"):
            raise UsageError(fluent, f"an action fluent of type {kind} has no action encoding")
        (booleans if kind == "bool" else moves).extend(model.variable_groundings[fluent])
    bound = move_bound(problem)
    parts: dict[str, spaces.Space] = {"moves": spaces.Box(-bound, bound, (len(moves),), dtype=np.float32)}
    if encoding == "multibinary":
        parts["booleans"] = spaces.MultiBinary(len(booleans))
    else:
        parts["primitive"] = spaces.Discrete(len(booleans) + 1)
    return ActionLayout(tuple(moves), tuple(booleans), encoding, spaces.Dict(parts))


def _shown(value: object) -> str:
    """A refused value as a message shows it: short, with its type."""
    text = repr(value)
    return f"{text if len(text) <= 60 else text[:57] + '...'} ({type(value).__name__})"


def _array(value: object, field: str, step: int) -> np.ndarray:
    """`value` as a numeric array; PreconditionError for text, None, objects or ragged nesting."""
    try:
        array = np.asarray(value)
    except (ValueError, TypeError):
        array = None
    if array is None or array.dtype.kind not in "biuf":
        raise PreconditionError(step, field, f"must be an array of numbers, got {_shown(value)}")
    return array


def _moves(value: object, box: spaces.Box, names: tuple[str, ...], step: int) -> np.ndarray:
    """The moves of an action: one finite real number per real action, within the box."""
    array = _array(value, "moves", step)
    if array.dtype.kind == "b":
        raise PreconditionError(step, "moves", f"must be real numbers, got booleans {array.tolist()}")
    if array.shape != box.shape:
        raise PreconditionError(step, "moves", f"must have shape {box.shape} ({', '.join(names)}), got shape {array.shape}")
    array = array.astype(float)
    if not np.all(np.isfinite(array)):
        raise PreconditionError(step, "moves", f"must be finite numbers, got {array.tolist()}")
    if np.any(array < box.low) or np.any(array > box.high):
        raise PreconditionError(step, "moves", f"must lie in [{float(box.low.min()):g}, {float(box.high.max()):g}], got {array.tolist()}")
    return array


def _booleans(value: object, count: int, step: int) -> np.ndarray:
    """The booleans of an action: one 0 or 1 per boolean action."""
    array = _array(value, "booleans", step)
    if array.shape != (count,):
        raise PreconditionError(step, "booleans", f"must have shape ({count},), one 0 or 1 per boolean action, got shape {array.shape}")
    if not np.all((array == 0) | (array == 1)):
        raise PreconditionError(step, "booleans", f"must be 0 or 1, got {array.tolist()}")
    return array == 1


def _primitive(value: object, count: int, step: int) -> int:
    """The primitive of an action: an integer in [0, count)."""
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise PreconditionError(step, "primitive", f"must be an integer in [0, {count - 1}], got {_shown(value)}")
    if not 0 <= int(value) < count:
        raise PreconditionError(step, "primitive", f"must be an integer in [0, {count - 1}], got {int(value)}")
    return int(value)
