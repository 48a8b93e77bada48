"""A plan as primitive steps (moves and boolean actions), run in batches through the exact model."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tamp_mj.actions import Action
from tamp_mj.planners.tamp.compiled import batch_states, state_row
from tamp_mj.planners.tamp.dynamics import SAME, Dynamics
from tamp_mj.planners.tamp.task import BooleanAction, State, Task


@dataclass(frozen=True)
class Step:
    """One primitive step: a move (flat real actions, or None), the boolean actions fired with it, and who chose the move.

    `origin` is how the move was found: 'sampling' (a cold sample the exact model
    accepted as drawn), 'gradient' (a sample only JaxPlan's relaxed gradient made work),
    'snapping' (a move snapped onto a landmark) or 'jaxplan' (JaxPlan's whole-plan
    optimiser).
    """

    move: np.ndarray | None = None
    booleans: tuple[BooleanAction, ...] = ()
    origin: str | None = None

    def action(self, dynamics: Dynamics) -> Action:
        """The step as a grounded Action: nonzero moves, true booleans."""
        action: Action = {}
        if self.move is not None:
            lifted = {name: np.asarray(value) for name, value in dynamics.unflatten(self.move).items()}
            action.update(dynamics.task.grounded(lifted))
        for boolean in self.booleans:
            action[boolean.grounded] = True
        return action

    @property
    def is_move(self) -> bool:
        """Whether the step moves and fires no boolean."""
        return not self.booleans


@dataclass(frozen=True)
class Rollout:
    """Exact rollouts of a batch of plans: the step at which each first earned reward (None: never), and the states."""

    goal_step: list[int | None]
    final: list[State]


def rollout(dynamics: Dynamics, start: State, plans: list[list[Step]]) -> Rollout:
    """Runs every plan from `start` in the exact (determinized) model, all at once."""
    task = dynamics.task
    count = len(plans)
    states = batch_states([start], task.state_names, count)
    lengths = np.array([len(p) for p in plans], dtype=int)
    horizon = int(lengths.max(initial=0))
    # Every plan's steps as arrays once, padded with empty steps: a step of the batch is a slice, not a Python loop.
    flat_moves, flat_booleans = arrays(dynamics, [p[t] if t < len(p) else Step() for p in plans for t in range(horizon)])
    moves = flat_moves.reshape(count, horizon, dynamics.dims)
    booleans = {n: v.reshape((count, horizon) + v.shape[1:]) for n, v in flat_booleans.items()}
    goal = np.zeros(count, dtype=int)  # 0: not yet
    for t in range(horizon):
        states, reward = dynamics.step(states, moves[:, t], {n: v[:, t] for n, v in booleans.items()})
        goal[(goal == 0) & (t < lengths) & (np.asarray(reward) > 0)] = t + 1
    return Rollout([int(g) if g else None for g in goal], [state_row(states, i) for i in range(count)])


def arrays(dynamics: Dynamics, steps: list[Step]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The moves and lifted boolean arrays of a batch of steps."""
    task = dynamics.task
    moves = np.zeros((len(steps), dynamics.dims))
    booleans = {n: np.zeros((len(steps),) + task.action_shape(n), bool) for n in dynamics.boolean_names}
    for i, step in enumerate(steps):
        if step.move is not None:
            moves[i] = step.move
        for b in step.booleans:
            booleans[b.name][(i,) + b.index] = True
    return moves, booleans


def after(dynamics: Dynamics, state: State, step: Step) -> State:
    """The exact (determinized) state after one step from `state`."""
    return afters(dynamics, [state], [step])[0]


def afters(dynamics: Dynamics, states: list[State], steps: list[Step]) -> list[State]:
    """The exact state after each step from its own state, all in one batch (a program call costs the same for 1 row or 1024)."""
    moves, booleans = arrays(dynamics, steps)
    nxt, _ = dynamics.step(batch_states(states, dynamics.task.state_names, len(states)), moves, booleans)
    return [state_row(nxt, i) for i in range(len(states))]


def trajectory(dynamics: Dynamics, start: State, steps: list[Step]) -> tuple[list[State], int | None]:
    """The exact states a plan visits (start first, one per step) and the step at which it first earned reward."""
    states, goal = [start], None
    for t, step in enumerate(steps):
        moves, booleans = arrays(dynamics, [step])
        nxt, reward = dynamics.step(batch_states([states[-1]], dynamics.task.state_names, 1), moves, booleans)
        states.append(state_row(nxt, 0))
        if goal is None and reward[0] > 0:
            goal = t + 1
    return states, goal


def same_state(task: Task, a: State, b: State) -> bool:
    """Whether two states are equal (reals to within SAME: the determinized dynamics are exact)."""
    return all(np.allclose(np.asarray(a[n], float), np.asarray(b[n], float), rtol=0.0, atol=SAME) for n in task.state_names)
