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


def branch_goal_steps(dynamics: Dynamics, start: State, steps: list[Step],
                      branches: list[tuple[int, list[Step]]], idle_fails: bool = False,
                      known: "KnownSteps | None" = None) -> list[int | None]:
    """The step at which each variant of a plan first earns reward (None: never), where a variant (b, suffix) is the
    plan's first b steps and then `suffix`.

    A variant shares the plan's rollout up to its branch: it leaves the plan's row there and
    runs only its own suffix, and it leaves the batch once it has earned the reward or run
    out of steps. The same verdicts as rolling out every whole variant, in fewer and smaller
    batches. With `idle_fails`, a variant also leaves it, unreached, at the first of its own
    steps that changes nothing: the passes that use it look for plans whose every step acts.
    The plan's own steps are kept in `known`, if given: a pass's last round rolls out the plan it returns.
    """
    task = dynamics.task
    count = len(branches)
    begin = np.array([b for b, _ in branches], dtype=int)
    length = np.array([len(suffix) for _, suffix in branches], dtype=int)
    offset = np.concatenate([[0], np.cumsum(length)]).astype(int)
    all_moves, all_booleans = arrays(dynamics, [step for _, suffix in branches for step in suffix])
    plan_moves, plan_booleans = arrays(dynamics, steps)
    goal = np.full(count, -1, dtype=int)
    plan_state = batch_states([start], task.state_names, 1)
    plan_goal: int | None = None
    active = np.zeros(0, dtype=int)
    states = {n: v[:0] for n, v in plan_state.items()}
    last_branch = int(begin.max(initial=0))
    for t in range(int((begin + length).max(initial=0)) + 1):
        spawned = np.flatnonzero(begin == t)
        if plan_goal is not None:
            goal[spawned] = plan_goal
        else:
            spawned = spawned[length[spawned] > 0]
            active = np.concatenate([active, spawned])
            states = {n: np.concatenate([states[n], np.repeat(plan_state[n], len(spawned), axis=0)]) for n in states}
        plan_row = t < last_branch and t < len(steps)
        if not plan_row and not len(active):
            break
        rows = offset[active] + (t - begin[active])
        moves = np.concatenate([plan_moves[t:t + 1] if plan_row else plan_moves[:0], all_moves[rows]])
        booleans = {n: np.concatenate([plan_booleans[n][t:t + 1] if plan_row else plan_booleans[n][:0], v[rows]])
                    for n, v in all_booleans.items()}
        batch = {n: np.concatenate([plan_state[n], states[n]]) if plan_row else states[n] for n in states}
        nxt, reward = dynamics.step(batch, moves, booleans)
        reward = np.asarray(reward) > 0
        if plan_row:
            if plan_goal is None and reward[0]:
                plan_goal = t + 1
            if known is not None:
                known.keep(state_row(plan_state, 0), steps[t], state_row(nxt, 0), bool(reward[0]))
            plan_state = {n: v[:1] for n, v in nxt.items()}
            nxt, reward = {n: v[1:] for n, v in nxt.items()}, reward[1:]
        goal[active[reward]] = t + 1
        going = ~reward & (t + 1 < begin[active] + length[active])
        if idle_fails:
            before = {n: v[1:] if plan_row else v for n, v in batch.items()}
            going &= _changed(task, before, nxt)
        active, states = active[going], {n: v[going] for n, v in nxt.items()}
    return [int(g) if g >= 0 else None for g in goal]


def _changed(task: Task, before: State, after: State) -> np.ndarray:
    """Per row of a batch, whether a step changed the state (reals by more than SAME)."""
    changed = np.zeros(len(next(iter(before.values()))), bool)
    for name in task.state_names:
        difference = np.abs(np.asarray(before[name], float) - np.asarray(after[name], float)) > SAME
        changed |= difference.any(axis=tuple(range(1, difference.ndim)))
    return changed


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


def trajectory(dynamics: Dynamics, start: State, steps: list[Step],
               known: KnownSteps | None = None) -> tuple[list[State], int | None]:
    """The exact states a plan visits (start first, one per step) and the step at which it first earned reward.

    A step that `known` has run from a state bit for bit the same is looked up, not run again."""
    states, goal = [start], None
    for t, step in enumerate(steps):
        state, rewarded = known.after(states[-1], step) if known is not None else _run(dynamics, states[-1], step)
        states.append(state)
        if goal is None and rewarded:
            goal = t + 1
    return states, goal


class KnownSteps:
    """The exact steps a plan's trajectories ran, by state and step, bit for bit: the post-passes roll out plan after
    plan that differ from an earlier one in a few steps, and a tidied step often leaves the state exactly where the
    untidied one did."""

    def __init__(self, dynamics: Dynamics) -> None:
        self.dynamics = dynamics
        self._after: dict[tuple, tuple[State, bool]] = {}

    def after(self, state: State, step: Step) -> tuple[State, bool]:
        """The exact state after `step` from `state`, and whether the step earned reward."""
        key = (_state_bytes(self.dynamics.task, state), _step_key(step))
        if key not in self._after:
            self._after[key] = _run(self.dynamics, state, step)
        return self._after[key]

    def keep(self, state: State, step: Step, after: State, rewarded: bool) -> None:
        """Keeps a step run elsewhere (a row of a larger batch, bit for bit the same as running it alone)."""
        self._after.setdefault((_state_bytes(self.dynamics.task, state), _step_key(step)), (after, rewarded))


def _run(dynamics: Dynamics, state: State, step: Step) -> tuple[State, bool]:
    """One exact step, alone in its batch: (the state after it, whether it earned reward)."""
    moves, booleans = arrays(dynamics, [step])
    nxt, reward = dynamics.step(batch_states([state], dynamics.task.state_names, 1), moves, booleans)
    return state_row(nxt, 0), bool(reward[0] > 0)


def _state_bytes(task: Task, state: State) -> bytes:
    """A state bit for bit, with each fluent's dtype."""
    return b"|".join(np.asarray(state[n]).dtype.str.encode() + np.asarray(state[n]).tobytes() for n in task.state_names)


def _step_key(step: Step) -> tuple:
    """What a step's outcome depends on: its move, bit for bit, and its booleans."""
    return (None if step.move is None else np.asarray(step.move, float).tobytes(), step.booleans)


# Reals are rounded to this many decimals in a state's key.
KEY_DECIMALS = 6


def state_key(task: Task, state: State) -> bytes:
    """A state's identity for duplicate detection: booleans exactly, reals rounded (`same_state` decides near a
    rounding boundary)."""
    ranges = task.model.variable_ranges
    parts = []
    for name in task.state_names:
        value = np.asarray(state[name])
        if ranges[name] in ("real", "int"):
            value = np.round(value.astype(float), KEY_DECIMALS) + 0.0
        parts.append(np.ascontiguousarray(value).tobytes())
    return b"|".join(parts)


def same_state(task: Task, a: State, b: State) -> bool:
    """Whether two states are equal (reals to within SAME: the determinized dynamics are exact)."""
    return all(np.allclose(np.asarray(a[n], float), np.asarray(b[n], float), rtol=0.0, atol=SAME) for n in task.state_names)
