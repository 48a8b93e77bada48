"""Generic passes over a found plan, each checked in the exact model: tidy moves, cut detours, merge concurrent steps."""

from __future__ import annotations

import numpy as np

from tamp_mj.planners.tamp.compiled import batch_states
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.plan import Step, after, afters, arrays, same_state, trajectory
from tamp_mj.planners.tamp.task import State


# A move with up to this many nonzero components has every zeroing of them checked in one batch (2**k rows);
# one with more is checked component by component.
_ZEROED_AT_ONCE = 6


def tidy_moves(dynamics: Dynamics, start: State, steps: list[Step]) -> list[Step]:
    """Zeroes every move component the exact model ignores (a blocked axis), and drops steps that do nothing.

    Cutting a detour can leave a step whose action no longer applies where it now stands.
    Neither a dropped step nor a zeroed component changes where the plan goes, so every
    step starts where the untidied plan puts it: one exact rollout and one batch of the
    zeroed variants replace a program call per step and component.
    """
    task = dynamics.task
    states, _ = trajectory(dynamics, start, steps)
    variants: dict[tuple[int, frozenset], State] = {}
    rows: list[tuple[tuple[int, frozenset], State, Step]] = []
    for k, step in enumerate(steps):
        if not (step.is_move and step.move is not None):
            continue
        dims = np.flatnonzero(step.move)
        if len(dims) > _ZEROED_AT_ONCE:
            continue
        for mask in range(1, 2 ** len(dims)):
            zeroed = frozenset(int(d) for i, d in enumerate(dims) if mask >> i & 1)
            rows.append(((k, zeroed), states[k], Step(_zero(step.move, zeroed))))
    if rows:
        variants = dict(zip((key for key, _, _ in rows), afters(dynamics, [r[1] for r in rows], [r[2] for r in rows])))
    tidied = []
    for k, step in enumerate(steps):
        state, outcome = states[k], states[k + 1]
        if same_state(task, outcome, state):
            continue
        if step.is_move:
            if step.move is None:
                continue
            original, zeroed = step.move, frozenset()
            for d in np.flatnonzero(original):
                trial = zeroed | {int(d)}
                moved = variants.get((k, trial))
                if moved is None:
                    moved = after(dynamics, state, Step(_zero(original, trial)))
                if same_state(task, moved, outcome):
                    zeroed = trial
                    step = Step(_zero(original, zeroed), origin=step.origin)
        tidied.append(step)
    return tidied


def _zero(move: np.ndarray, dims: frozenset) -> np.ndarray:
    """`move` with the components `dims` set to zero."""
    zeroed = move.copy()
    zeroed[sorted(dims)] = 0.0
    return zeroed


def shorten(dynamics: Dynamics, start: State, macros: list[tuple[Step, ...]]) -> list[tuple[Step, ...]]:
    """Removes runs of macro steps (detours) as long as the plan still earns its reward; the shortest such plan wins."""
    while len(macros) > 1:
        candidates = [(i, j) for i in range(len(macros)) for j in range(i + 1, len(macros) + 1) if j - i < len(macros)]
        reached = _reaches_without(dynamics, start, macros, candidates)
        working = [(sum(len(m) for m in macros[:i] + macros[j:]), k) for k, (i, j) in enumerate(candidates) if reached[k]]
        if not working:
            return macros
        _, best = min(working)
        i, j = candidates[best]
        macros = macros[:i] + macros[j:]
    return macros


def _reaches_without(dynamics: Dynamics, start: State, macros: list[tuple[Step, ...]],
                     candidates: list[tuple[int, int]]) -> np.ndarray:
    """Whether the plan without macros i..j-1 still earns the reward, for each (i, j) in `candidates`.

    A candidate runs the plan's own steps up to macro i: it branches off the plan's row when
    the plan gets there and runs only the rest, and leaves the batch once it has earned the
    reward or run out of steps. The same verdicts as rolling out every whole candidate plan,
    in fewer and smaller batches.
    """
    task = dynamics.task
    steps = [s for m in macros for s in m]
    moves, booleans = arrays(dynamics, steps)
    bounds = np.cumsum([0] + [len(m) for m in macros])
    begin = np.array([bounds[i] for i, _ in candidates], dtype=int)
    offset = np.array([bounds[j] - bounds[i] for i, j in candidates], dtype=int)  # a candidate's step t is the plan's t + offset
    end = len(steps) - offset  # a candidate's length
    reached = np.zeros(len(candidates), bool)
    plan_state = batch_states([start], task.state_names, 1)
    plan_reached = False
    active = np.zeros(0, dtype=int)
    states = {n: v[:0] for n, v in plan_state.items()}
    last_branch = int(begin.max(initial=0))
    # Up to the last branch too: the plan less its last macro, where that macro is the shortest, ends
    # where it branches, and its verdict is the plan's own there.
    for t in range(max(int(end.max(initial=0)), last_branch + 1)):
        spawned = np.flatnonzero(begin == t)
        if plan_reached:
            reached[spawned] = True
        else:
            spawned = spawned[end[spawned] > t]
            active = np.concatenate([active, spawned])
            states = {n: np.concatenate([states[n], np.repeat(plan_state[n], len(spawned), axis=0)]) for n in states}
        plan_row = t < last_branch
        if not plan_row and not len(active):
            break
        index = np.concatenate([[t] if plan_row else [], t + offset[active]]).astype(int)
        batch = {n: np.concatenate([plan_state[n], states[n]]) if plan_row else states[n] for n in states}
        nxt, reward = dynamics.step(batch, moves[index], {n: v[index] for n, v in booleans.items()})
        reward = np.asarray(reward) > 0
        if plan_row:
            plan_reached = plan_reached or bool(reward[0])
            plan_state = {n: v[:1] for n, v in nxt.items()}
            nxt, reward = {n: v[1:] for n, v in nxt.items()}, reward[1:]
        reached[active[reward]] = True
        going = ~reward & (t + 1 < end[active])
        active, states = active[going], {n: v[going] for n, v in nxt.items()}
    return reached


def merge_concurrent(dynamics: Dynamics, start: State, steps: list[Step],
                     visited: list[State] | None = None) -> list[Step]:
    """Merges each step into the one before it wherever one step of both gives the exact outcome of the two in turn.

    In a domain that makes concurrent actions a no-op nothing merges; in one that allows
    them, plans get shorter. A merge keeps the plan's states, so every check starts from a
    state of the unmerged plan (`visited`, its trajectory, computed if not given); the
    merges of adjacent original steps are checked in one batch, chained merges one by one.
    """
    if len(steps) < 2:
        return list(steps)
    task = dynamics.task
    states = visited if visited is not None else trajectory(dynamics, start, steps)[0]
    pairs = [(i, _combined(steps[i - 1], steps[i])) for i in range(1, len(steps))]
    pairs = [(i, combined) for i, combined in pairs if combined is not None]
    outcomes = dict(zip((i for i, _ in pairs), afters(dynamics, [states[i - 1] for i, _ in pairs],
                                                      [c for _, c in pairs]))) if pairs else {}
    merged: list[Step] = [steps[0]]
    first = 0  # where the last merged step starts, as an index into the trajectory
    for index in range(1, len(steps)):
        last, step = merged[-1], steps[index]
        combined = _combined(last, step)
        if combined is not None:
            before = states[first]
            after_one = outcomes[index] if first == index - 1 else after(dynamics, before, combined)
            if same_state(task, after_one, states[index + 1]) and not same_state(task, after_one, before):
                merged[-1] = combined
                continue
        first = index
        merged.append(step)
    return merged


def _combined(first: Step, second: Step) -> Step | None:
    """One step doing what both do, or None if they set the same action."""
    if first.move is not None and second.move is not None and np.any(first.move) and np.any(second.move):
        return None
    if set(first.booleans) & set(second.booleans):
        return None
    mover = first if first.move is not None and np.any(first.move) else second
    return Step(mover.move, first.booleans + second.booleans, mover.origin)
