"""A goal-distance heuristic read off the domain's own reward expression: how far each state is from earning it.

The reward `if C then a else b` (a > b) pays when C holds; the distance of C is 0
exactly when it holds and grows with how much of it fails: a conjunction sums the
distances of its parts, a disjunction (and `exists`) takes the smallest, `forall`
sums over objects, a comparison is its normalised numeric gap, a boolean fluent 1
when false. On can_storage this is the number of cans not on the fullest shelf;
on the test domain, the normalised distance to the corner.
"""

from __future__ import annotations

from typing import Callable, Mapping

import numpy as np

from tamp_mj.errors import PlanningError
from tamp_mj.planners.tamp.task import Task

Values = Mapping[str, np.ndarray]
Binding = Mapping[str, int]


class RewardDistance:
    """h(states) for a batch: the relaxed distance of each state to the reward's condition."""

    name = "reward"

    def __init__(self, task: Task) -> None:
        self.task = task
        self._current = {nxt: cur for cur, nxt in task.model.next_state.items()}
        self._distance = self._goal(task.model.reward)
        self._alternatives = self._choices(task.model.reward)

    def __call__(self, states: Values) -> np.ndarray:
        """The distance of every state of the batch (states[name] has the batch first)."""
        batch = len(next(iter(states.values())))
        return np.broadcast_to(self._distance(states, {}), (batch,)).astype(float)

    def alternatives(self, states: Values) -> np.ndarray | None:
        """The distance to each alternative of a goal `exists_{?x} [G(?x)]`, one per binding of its variables (an
        object, for one variable): (batch, bindings); None for a goal of another form."""
        if self._alternatives is None:
            return None
        batch = len(next(iter(states.values())))
        return np.stack([np.broadcast_to(d(states, {}), (batch,)).astype(float) for d in self._alternatives], axis=1)

    # ---- the reward's goal ---------------------------------------------------

    def _choices(self, reward) -> list[Callable[[Values, Binding], np.ndarray]] | None:
        """Per binding of the goal's outermost `exists`, its body's distance; None if the goal has no such `exists`."""
        kind, op = reward.etype
        if not (kind == "control" and op == "if" and _constant(reward.args[1]) is not None
                and _constant(reward.args[2]) is not None and _constant(reward.args[1]) > _constant(reward.args[2])):
            return None
        condition = reward.args[0]
        if condition.etype != ("aggregation", "exists"):
            return None
        *variables, body = condition.args
        part = self._d(body)
        return [lambda v, b, extra=extra: part(v, {**b, **extra}) for extra in self._bindings(variables)]

    def _goal(self, expr) -> Callable[[Values, Binding], np.ndarray]:
        kind, op = expr.etype
        if kind == "control" and op == "if":
            condition, then, otherwise = expr.args
            if _constant(then) is not None and _constant(otherwise) is not None:
                if _constant(then) > _constant(otherwise):
                    return self._d(condition)
                return self._d_not(condition)
        if kind == "arithmetic" and op == "+":
            parts = [self._goal(a) for a in expr.args]
            return lambda v, b: sum(p(v, b) for p in parts)
        if kind in ("boolean", "relational", "aggregation", "pvar"):
            return self._d(expr)
        raise PlanningError(f"{self.task.domain_path}: reward: no goal condition to measure a distance to ({kind} {op})")

    # ---- distances of boolean expressions (0 where true) ----------------------

    def _d(self, expr) -> Callable[[Values, Binding], np.ndarray]:
        kind, op = expr.etype
        if kind == "boolean":
            if op == "^":
                parts = [self._d(a) for a in expr.args]
                return lambda v, b: sum(p(v, b) for p in parts)
            if op == "|":
                parts = [self._d(a) for a in expr.args]
                return lambda v, b: np.minimum.reduce([np.broadcast_to(p(v, b), _shape(v)) for p in parts])
            if op == "~":
                return self._d_not(expr.args[0])
            if op == "=>":
                first, second = self._d_not(expr.args[0]), self._d(expr.args[1])
                return lambda v, b: np.minimum(first(v, b), second(v, b))
        if kind == "aggregation" and op in ("exists", "forall"):
            *variables, body = expr.args
            part = self._d(body)
            reduce = np.min if op == "exists" else np.sum
            return lambda v, b: reduce([part(v, {**b, **extra}) for extra in self._bindings(variables)], axis=0)
        if kind == "relational":
            left, right = (self._value(a) for a in expr.args)
            scale = self.task.scale
            gaps = {
                ">=": lambda x, y: np.maximum(0.0, y - x),
                ">": lambda x, y: np.maximum(0.0, y - x) + (x <= y) * 1e-6,
                "<=": lambda x, y: np.maximum(0.0, x - y),
                "<": lambda x, y: np.maximum(0.0, x - y) + (x >= y) * 1e-6,
                "==": lambda x, y: np.abs(x - y),
                "~=": lambda x, y: (x == y) * 1.0,
            }
            gap = gaps[op]
            return lambda v, b: gap(left(v, b), right(v, b)) / scale
        truth = self._value(expr)
        return lambda v, b: 1.0 - np.asarray(truth(v, b), dtype=float)

    def _d_not(self, expr) -> Callable[[Values, Binding], np.ndarray]:
        positive = self._d(expr)
        return lambda v, b: (positive(v, b) == 0.0).astype(float)

    # ---- numeric values ---------------------------------------------------------

    def _value(self, expr) -> Callable[[Values, Binding], np.ndarray]:
        kind, op = expr.etype
        if kind == "constant":
            value = float(expr.args)
            return lambda v, b: value
        if kind == "pvar":
            return self._fluent(expr)
        if kind == "arithmetic":
            parts = [self._value(a) for a in expr.args]
            if len(parts) == 1 and op == "-":
                return lambda v, b: -parts[0](v, b)
            ops = {"+": np.add, "-": np.subtract, "*": np.multiply, "/": np.divide}
            combine = ops[op]
            return lambda v, b: _fold(combine, [p(v, b) for p in parts])
        if kind == "func" and op in ("min", "max", "abs"):
            parts = [self._value(a) for a in expr.args]
            fn = {"min": np.minimum, "max": np.maximum}.get(op)
            if op == "abs":
                return lambda v, b: np.abs(parts[0](v, b))
            return lambda v, b: _fold(fn, [p(v, b) for p in parts])
        if kind in ("boolean", "relational") or (kind == "aggregation" and op in ("exists", "forall")):
            distance = self._d(expr)
            return lambda v, b: (distance(v, b) == 0.0).astype(float)
        if kind == "control" and op == "if":
            condition, then, otherwise = self._d(expr.args[0]), self._value(expr.args[1]), self._value(expr.args[2])
            return lambda v, b: np.where(condition(v, b) == 0.0, then(v, b), otherwise(v, b))
        if kind == "aggregation" and op in ("sum", "prod", "minimum", "maximum", "avg"):
            *variables, body = expr.args
            part = self._value(body)
            reduce = {"sum": np.sum, "prod": np.prod, "minimum": np.min, "maximum": np.max, "avg": np.mean}[op]
            return lambda v, b: reduce([np.broadcast_to(part(v, {**b, **x}), _shape(v)) for x in self._bindings(variables)], axis=0)
        raise PlanningError(f"{self.task.domain_path}: reward: cannot measure a distance through {kind} {op}")

    def _fluent(self, expr) -> Callable[[Values, Binding], np.ndarray]:
        name, arguments = expr.args
        name = self._current.get(name, name)
        model = self.task.model
        params = model.variable_params[name]
        if name in self.task.non_fluents:
            table = self.task.non_fluents[name]
            return lambda v, b: table[self._index(arguments, params, b)]
        if name not in self.task.state_names:
            raise PlanningError(f"{self.task.domain_path}: reward reads {name}, which is no state fluent or non-fluent")
        return lambda v, b: np.asarray(v[name])[(slice(None),) + self._index(arguments, params, b)]

    def _index(self, arguments, params, binding: Binding) -> tuple[int, ...]:
        model = self.task.model
        index = []
        for argument, kind in zip(arguments or (), params):
            if argument in binding:
                index.append(binding[argument])
            else:
                index.append(model.type_to_objects[kind].index(argument))
        return tuple(index)

    def _bindings(self, variables) -> list[dict[str, int]]:
        bindings = [{}]
        for _, (variable, kind) in variables:
            count = len(self.task.model.type_to_objects[kind])
            bindings = [{**b, variable: i} for b in bindings for i in range(count)]
        return bindings


def _constant(expr) -> float | None:
    return float(expr.args) if expr.etype[0] == "constant" else None


def _shape(values: Values) -> tuple[int, ...]:
    return (len(next(iter(values.values()))),)


def _fold(fn, parts):
    result = parts[0]
    for part in parts[1:]:
        result = fn(result, part)
    return result
