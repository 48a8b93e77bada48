"""Generic passes over a found plan, each checked in the exact model: tidy moves, cut detours, merge concurrent steps."""

from __future__ import annotations

import numpy as np

from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.plan import (KnownSteps, Step, after, afters, branch_goal_steps, same_state, state_key,
                                        trajectory)
from tamp_mj.planners.tamp.task import State


# A move with up to this many nonzero components has every zeroing of them checked in one batch (2**k rows);
# one with more is checked component by component.
_ZEROED_AT_ONCE = 6


def tidy_moves(dynamics: Dynamics, start: State, steps: list[Step], known: KnownSteps | None = None) -> list[Step]:
    """Zeroes every move component the exact model ignores (a blocked axis), and drops steps that do nothing.

    Cutting a detour can leave a step whose action no longer applies where it now stands.
    Neither a dropped step nor a zeroed component changes where the plan goes, so every
    step starts where the untidied plan puts it: one exact rollout and one batch of the
    zeroed variants replace a program call per step and component. `known`: exact steps already run.
    """
    task = dynamics.task
    states, _ = trajectory(dynamics, start, steps, known)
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


def polish(dynamics: Dynamics, start: State, macros: list[tuple[Step, ...]],
           known: KnownSteps | None = None) -> list[Step]:
    """The found plan with its detours cut (`shorten`) and its moves tidied and folded (`fold_moves`); after a fold,
    its loops cut (`cut_loops`) and folded again until neither makes it shorter.

    A fold can leave a loop that no cut of the search's macro steps could take: the arm
    sent to another shelf and back, where what it did there is folded away. `known` keeps the exact steps the passes
    run: each pass rolls out the plan the last one left."""
    known = known if known is not None else KnownSteps(dynamics)
    steps = tidy_moves(dynamics, start, [s for m in shorten(dynamics, start, macros, known) for s in m], known)
    while True:
        folded = fold_moves(dynamics, start, steps, known)
        if len(folded) == len(steps):
            return steps
        # A folded move may carry a component the exact model ignores.
        steps = tidy_moves(dynamics, start, folded, known)
        cut = cut_loops(dynamics, start, steps, known)
        if len(cut) == len(steps):
            return steps
        steps = cut


def cut_loops(dynamics: Dynamics, start: State, steps: list[Step], known: KnownSteps | None = None) -> list[Step]:
    """The plan without the steps between two visits of one state, the latest return to each state first; only
    visits before the goal count, so that every later step acts as before and the goal is earned where it was.
    `known`: exact steps already run."""
    task = dynamics.task
    states, goal = trajectory(dynamics, start, steps, known)
    end = len(steps) if goal is None else goal
    # State keys find the candidates in one pass; same_state decides.
    last = {state_key(task, state): j for j, state in enumerate(states[:end])}
    kept, i = [], 0
    while i < end:
        back = last[state_key(task, states[i])]
        if back > i and same_state(task, states[i], states[back]):
            i = back
            continue
        kept.append(steps[i])
        i += 1
    return kept + steps[end:]


def _zero(move: np.ndarray, dims: frozenset) -> np.ndarray:
    """`move` with the components `dims` set to zero."""
    zeroed = move.copy()
    zeroed[sorted(dims)] = 0.0
    return zeroed


LONGEST_CUT = 8
"""The most macro steps one cut removes. Every run could be tried, but their number grows with the square of
the plan's length, and on 19 plans of the benchmark's classes (up to 92 macro steps) every cut that worked
removed one or two."""


def shorten(dynamics: Dynamics, start: State, macros: list[tuple[Step, ...]],
            known: KnownSteps | None = None) -> list[tuple[Step, ...]]:
    """Removes runs of up to LONGEST_CUT macro steps (detours) as long as the plan still earns its reward; the shortest
    such plan wins. `known` keeps the exact steps of the plans rolled out."""
    while len(macros) > 1:
        candidates = [(i, j) for i in range(len(macros)) for j in range(i + 1, min(i + LONGEST_CUT, len(macros)) + 1)
                      if j - i < len(macros)]
        steps = [step for macro in macros for step in macro]
        bounds = np.cumsum([0] + [len(m) for m in macros])
        reached = branch_goal_steps(dynamics, start, steps, [(bounds[i], steps[bounds[j]:]) for i, j in candidates],
                                    known=known)
        working = [(len(steps) - (bounds[j] - bounds[i]), k) for k, (i, j) in enumerate(candidates)
                   if reached[k] is not None]
        if not working:
            return macros
        _, best = min(working)
        i, j = candidates[best]
        macros = macros[:i] + macros[j:]
    return macros


Fold = tuple[int, int | None]
"""A fold of a plan's move step k: dropped (None), or added to move step `other` of the same plan."""


def fold_moves(dynamics: Dynamics, start: State, steps: list[Step], known: KnownSteps | None = None) -> list[Step]:
    """Drops move steps where the plan still earns its reward with the move left out or added to the plan's next or
    previous move, until no fold makes it shorter.

    A move put there by the search is often a detour only in combination: a can carried
    elsewhere, and the arm brought back by the next move. Folding the two into one keeps
    every later step where it was and lets the boolean between them act where the arm
    already stands; the exact model decides whether it still works there. Each round checks
    every single fold, then the working ones together: the best, then the best two that touch
    different steps, and so on, and keeps the shortest plan of all (a round costs a rollout
    per step of the plan, so taking several folds in one round saves rounds). `known` keeps the exact steps of the
    plans rolled out.
    """
    while True:
        moving = [k for k, step in enumerate(steps) if step.is_move and step.move is not None and np.any(step.move)]
        folds: list[Fold] = []
        for position, k in enumerate(moving):
            folds.append((k, None))
            folds += [(k, moving[p]) for p in (position - 1, position + 1) if 0 <= p < len(moving)]
        if not folds:
            return steps
        singles = _fold_goals(dynamics, start, steps, [[f] for f in folds], known)
        working = sorted((goal, i) for i, goal in enumerate(singles) if goal is not None and goal < len(steps))
        if not working:
            return steps
        chain: list[Fold] = []
        touched: set[int] = set()
        for _, i in working:
            k, other = folds[i]
            if not {k, other} & touched:
                chain.append(folds[i])
                touched |= {k, other} - {None}
        combined = [chain[:n] for n in range(2, len(chain) + 1)]
        goals = _fold_goals(dynamics, start, steps, combined) if combined else []
        best_goal, best = working[0][0], [folds[working[0][1]]]
        for goal, group in zip(goals, combined):
            if goal is not None and goal < best_goal:
                best_goal, best = goal, group
        steps = _folded(steps, best)[:best_goal]


def _folded(steps: list[Step], folds: list[Fold]) -> list[Step]:
    """The plan with every fold applied: each move k added to its `other` (if any), then dropped."""
    folded = list(steps)
    for k, other in folds:
        if other is not None:
            folded[other] = Step(folded[other].move + steps[k].move, origin=folded[other].origin)
    dropped = {k for k, _ in folds}
    return [step for i, step in enumerate(folded) if i not in dropped]


def _fold_goals(dynamics: Dynamics, start: State, steps: list[Step], groups: list[list[Fold]],
                known: KnownSteps | None = None) -> list[int | None]:
    """The step at which the plan with each group of folds applied earns its reward (None: never, or a step idle)."""
    branches = []
    for group in groups:
        first = min(step for fold in group for step in fold if step is not None)
        branches.append((first, _folded(steps, group)[first:]))
    return branch_goal_steps(dynamics, start, steps, branches, idle_fails=True, known=known)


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
