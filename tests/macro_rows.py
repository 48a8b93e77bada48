"""Random macro-step rows of a task for the tests of its compiled programs: states, moves and one boolean per row."""

from __future__ import annotations

import numpy as np

from tamp_mj.planners.tamp.compiled import batch_states


def random_macro_rows(task, dynamics, rows: int, rng: np.random.Generator) -> tuple[dict, np.ndarray, dict]:
    """`rows` copies of the task's start state, each with a move drawn from N(0, 3) and one random boolean action."""
    states = batch_states([task.initial], task.state_names, rows)
    moves = rng.normal(0.0, 3.0, (rows, dynamics.dims))
    booleans = {n: np.zeros((rows,) + task.action_shape(n), bool) for n in dynamics.boolean_names}
    for i in range(rows):
        b = task.booleans[rng.integers(len(task.booleans))]
        booleans[b.name][(i,) + b.index] = True
    return states, moves, booleans
