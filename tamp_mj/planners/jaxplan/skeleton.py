"""A plan skeleton (which boolean action fires at each step, where the moves go) and the JaxPlan policy that follows it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from tamp_mj.actions import Action, MOVE_ACTIONS, boolean_parts, split
from tamp_mj.errors import PlanningError
from tamp_mj.planners.jaxplan.library import planner as jp
from tamp_mj.problem import Problem

# The key under which a skeleton travels in JaxPlan's policy hyper-parameters: a
# runtime input, so one compiled planner serves every skeleton of its horizon.
SKELETON_KEY = "skeleton__"

# Standard deviation of the initial moves: near zero, so JaxPlan has to find every move itself.
INIT_STDDEV = 0.01


@dataclass(frozen=True)
class Skeleton:
    """The discrete part of a plan: per step, the lifted boolean action values, and the steps whose moves are free."""

    booleans: dict[str, np.ndarray]
    free: np.ndarray
    length: int
    moves: dict[str, np.ndarray]
    grasps: np.ndarray

    def hyperparams(self) -> dict[str, Any]:
        """The skeleton as JaxPlan policy hyper-parameters."""
        return {SKELETON_KEY: {**self.booleans, "free__": self.free}}

    def warm_start(self, back_off: float = 0.0) -> dict[str, np.ndarray]:
        """Plan parameters that repeat the source plan's moves, each approach to a grasp stopping `back_off` short."""
        moves = {name: value.copy() for name, value in self.moves.items()}
        before_grasp = self.free * np.roll(self.grasps, -1)
        moves["move_y"] = moves["move_y"] - back_off * before_grasp * (moves["move_y"] > back_off)
        return moves


def skeleton_from_plan(problem: Problem, plan: Sequence[Action], horizon: int) -> Skeleton:
    """Keeps a plan's boolean actions and erases its moves' values, padding with no-op steps to `horizon`.

    Every pick-up and put-down gets a free move right before it, so the arm can
    leave the shelf's front edge first: on the edge, the relaxed safe-position
    test is 1/2 and a put-down there would leave half the can in the gripper.
    """
    steps = _with_approach_moves(plan)
    if len(steps) > horizon:
        raise PlanningError(f"a skeleton of {len(steps)} steps does not fit the horizon {horizon}")
    model = problem.model
    booleans = {
        name: _shaped(model, name, horizon)
        for name, prange in model.variable_ranges.items()
        if model.variable_types[name] == "action-fluent" and prange == "bool"
    }
    free = np.zeros(horizon, dtype=np.float32)
    moves = {name: np.zeros(horizon, dtype=np.float32) for name in MOVE_ACTIONS}
    grasps = np.zeros(horizon, dtype=np.float32)
    for step, parts in enumerate(steps):
        if isinstance(parts, dict):
            free[step] = 1.0
            for name in MOVE_ACTIONS:
                moves[name][step] = float(parts.get(name, 0.0))
            continue
        grasps[step] = float(split(parts[0])[0] == "pick-up")
        for name in parts:
            lifted, objects = split(name)
            index = tuple(model.object_indices(objects)) if objects else ()
            booleans[lifted][(step,) + index] = 1.0
    return Skeleton(booleans, free, len(steps), moves, grasps)


def _with_approach_moves(plan: Sequence[Action]) -> list[list[str] | Action]:
    """The plan's steps as boolean parts or, for a free step, its move, with a free step before each grasp and release."""
    steps: list[list[str] | Action] = []
    for action in plan:
        parts = boolean_parts(action)
        if not parts:
            # An action with neither a boolean nor a nonzero move does nothing: no free step for it.
            if any(float(action.get(m, 0.0)) != 0.0 for m in MOVE_ACTIONS):
                steps.append(dict(action))
            continue
        grasp = split(parts[0])[0] in ("pick-up", "put-down")
        if grasp and (not steps or not isinstance(steps[-1], dict)):
            steps.append({})
        steps.append(parts)
    return steps


def _shaped(model, name: str, horizon: int) -> np.ndarray:
    params = model.variable_params[name]
    shape = tuple(len(model.type_to_objects[p]) for p in params)
    return np.zeros((horizon,) + shape, dtype=np.float32)


class JaxSkeletonPlan(jp.JaxPlan):
    """A straight-line plan whose boolean actions come from a skeleton; only the free steps' moves are trained."""

    history_dependent = False

    def __init__(self, stddev: float = INIT_STDDEV) -> None:
        super().__init__()
        self._stddev = stddev

    def __str__(self) -> str:
        return f"JaxSkeletonPlan(stddev={self._stddev})"

    def compile(self, compiled, _bounds, horizon, preprocessor=None) -> None:
        rddl = compiled.rddl
        shapes, bounds, _, _ = self._calculate_action_info(compiled, _bounds, horizon)
        self.bounds = bounds
        ranges = rddl.variable_ranges
        moves = [name for name in shapes if ranges[name] != "bool"]
        real = compiled.REAL

        def actions_at(params, hyperparams, step, hard):
            skeleton = hyperparams[SKELETON_KEY]
            # A step the skeleton leaves without a move stays still, whatever its parameter says.
            free = skeleton["free__"][step]
            actions = {}
            for name in shapes:
                if ranges[name] == "bool":
                    value = skeleton[name][step]
                    actions[name] = value > 0.5 if hard else jnp.asarray(value, dtype=real)
                else:
                    value = free * jnp.asarray(params[name][step], dtype=real)
                    actions[name] = jnp.clip(value, *bounds[name]) if hard else value
            return actions

        def train_policy(key, params, hyperparams, step, fls, fls_hist):
            return actions_at(params, hyperparams, step, hard=False)

        def test_policy(key, params, hyperparams, step, fls, fls_hist):
            return actions_at(params, hyperparams, step, hard=True)

        def projection(params, hyperparams):
            clipped = {name: jnp.clip(value, *bounds[name]) for name, value in params.items()}
            return clipped, jnp.array(True, dtype=jnp.bool_)

        def initializer(key, hyperparams, fls):
            params = {}
            for name in moves:
                key, subkey = jax.random.split(key)
                params[name] = self._stddev * jax.random.normal(subkey, shapes[name], dtype=real)
            return params

        self.train_policy = train_policy
        self.test_policy = test_policy
        self.projection = projection
        self.initializer = initializer

    def guess_next_epoch(self, params):
        # One step of the plan has been executed: what followed it now comes first.
        return jax.tree_util.tree_map(lambda p: jnp.append(p[1:], p[-1:], axis=0), params)
