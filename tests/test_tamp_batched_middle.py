"""Batched programs' middle shape: chunks of up to MIDDLE_BATCH rows, alone or past BATCH, once it has paid."""

from __future__ import annotations

import jax
import numpy as np

from macro_rows import random_macro_rows
from tamp_mj import load_problem
from tamp_mj.planners.tamp import batched
from tamp_mj.planners.tamp.batched import BATCH, MIDDLE_BATCH, SMALL_BATCH, BatchedProgram
from tamp_mj.planners.tamp.compiled import cached, task_key
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.task import Task


def _dynamics() -> Dynamics:
    problem = load_problem(1)
    task = Task.from_model(problem.model, problem.domain_path, problem.instance_path)
    return cached(("dynamics",) + task_key(task) + (1.0,), lambda: Dynamics(task, 1.0))


def _same(a, b) -> bool:
    return all(np.array_equal(x, y, equal_nan=True) for x, y in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)))


def test_middle_chunks_move_to_the_middle_binary_once_it_has_paid_and_get_the_full_batchs_rows_bit_for_bit(monkeypatch):
    monkeypatch.setattr(batched, "SMALL_CALLS", 2)
    dynamics = _dynamics()
    stored = dynamics._programs._macro.program
    middle, full = BatchedProgram(stored), BatchedProgram(stored)
    full.runs_at = {size: False for size in full.runs_at}
    rng = np.random.default_rng(2)
    for rows in (SMALL_BATCH + 1, MIDDLE_BATCH, 200, BATCH + 3, BATCH + MIDDLE_BATCH + 1):
        states, moves, booleans = random_macro_rows(dynamics.task, dynamics, rows, rng)
        args = (states, moves, booleans, rng.random(rows) < 0.7)
        got = middle(dynamics._constants, args)
        assert got[0].shape == (rows,) and _same(got, full(dynamics._constants, args))
    assert middle.runs_at[MIDDLE_BATCH] is True
