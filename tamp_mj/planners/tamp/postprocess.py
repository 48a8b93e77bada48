"""Generic passes over a found plan, each checked in the exact model: tidy moves, cut detours, merge concurrent steps."""

from __future__ import annotations

import numpy as np

from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.plan import Step, after, rollout, same_state
from tamp_mj.planners.tamp.task import State


def tidy_moves(dynamics: Dynamics, start: State, steps: list[Step]) -> list[Step]:
    """Zeroes every move component the exact model ignores (a blocked axis), and drops steps that do nothing.

    Cutting a detour can leave a step whose action no longer applies where it now stands.
    """
    task = dynamics.task
    tidied, state = [], start
    for step in steps:
        outcome = after(dynamics, state, step)
        if same_state(task, outcome, state):
            continue
        if step.is_move:
            if step.move is None:
                continue
            for d in np.flatnonzero(step.move):
                zeroed = step.move.copy()
                zeroed[d] = 0.0
                if same_state(task, after(dynamics, state, Step(zeroed)), outcome):
                    step = Step(zeroed, origin=step.origin)
        tidied.append(step)
        state = outcome
    return tidied


def shorten(dynamics: Dynamics, start: State, macros: list[tuple[Step, ...]]) -> list[tuple[Step, ...]]:
    """Removes runs of macro steps (detours) as long as the plan still earns its reward; the shortest such plan wins."""
    while len(macros) > 1:
        candidates = [(i, j) for i in range(len(macros)) for j in range(i + 1, len(macros) + 1) if j - i < len(macros)]
        plans = [[s for m in macros[:i] + macros[j:] for s in m] for i, j in candidates]
        reached = rollout(dynamics, start, plans).goal_step
        working = [(len(plans[k]), k) for k in range(len(candidates)) if reached[k] is not None]
        if not working:
            return macros
        _, best = min(working)
        i, j = candidates[best]
        macros = macros[:i] + macros[j:]
    return macros


def merge_concurrent(dynamics: Dynamics, start: State, steps: list[Step]) -> list[Step]:
    """Merges each step into the one before it wherever one step of both gives the exact outcome of the two in turn.

    In a domain that makes concurrent actions a no-op nothing merges; in one that allows
    them, plans get shorter.
    """
    if len(steps) < 2:
        return list(steps)
    task = dynamics.task
    merged: list[Step] = [steps[0]]
    before = start
    for index in range(1, len(steps)):
        last, step = merged[-1], steps[index]
        combined = _combined(last, step)
        if combined is not None:
            after_both = after(dynamics, after(dynamics, before, last), step)
            after_one = after(dynamics, before, combined)
            if same_state(task, after_one, after_both) and not same_state(task, after_one, before):
                merged[-1] = combined
                continue
        before = after(dynamics, before, last)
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
