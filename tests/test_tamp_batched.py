"""Batched programs (fixed shapes, the small and middle ones once they pay) and the rates kept per state."""

from __future__ import annotations

import jax
import numpy as np

from macro_rows import random_macro_rows
from tamp_mj import load_problem
from tamp_mj.planners.tamp import batched
from tamp_mj.planners.tamp.batched import BATCH, MIDDLE_BATCH, SMALL_BATCH, BatchedProgram
from tamp_mj.planners.tamp.compiled import batch_states, cached, task_key
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.plan import Step, after
from tamp_mj.planners.tamp.sensitivity import Sensitivities, sensitivity
from tamp_mj.planners.tamp.task import Task


def _dynamics() -> Dynamics:
    problem = load_problem(1)
    task = Task.from_model(problem.model, problem.domain_path, problem.instance_path)
    return cached(("dynamics",) + task_key(task) + (1.0,), lambda: Dynamics(task, 1.0))


def _same(a, b) -> bool:
    return all(np.array_equal(x, y, equal_nan=True) for x, y in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)))


def test_small_calls_move_to_the_small_binary_once_it_has_paid_and_get_the_full_batchs_rows_bit_for_bit(monkeypatch):
    monkeypatch.setattr(batched, "SMALL_CALLS", 3)
    dynamics = _dynamics()
    stored = dynamics._programs._macro.program
    small, full = BatchedProgram(stored), BatchedProgram(stored)
    full.runs_at[SMALL_BATCH] = False
    rng = np.random.default_rng(1)
    for rows in (5, 17, SMALL_BATCH, 3, 1):
        states, moves, booleans = random_macro_rows(dynamics.task, dynamics, rows, rng)
        args = (states, moves, booleans, rng.random(rows) < 0.7)
        assert _same(small(dynamics._constants, args), full(dynamics._constants, args))
    assert small.runs_at[SMALL_BATCH] is True
    # More rows than the small shape holds run at a larger one, with the full shape's rows.
    states, moves, booleans = random_macro_rows(dynamics.task, dynamics, SMALL_BATCH + 1, rng)
    args = (states, moves, booleans, np.ones(SMALL_BATCH + 1, bool))
    works = small(dynamics._constants, args)[0]
    assert works.shape == (SMALL_BATCH + 1,) and _same(works, full(dynamics._constants, args)[0])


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


def test_a_program_not_stored_on_disk_never_runs_small():
    assert BatchedProgram(jax.jit(lambda constants, x: x + constants)).runs_at == {SMALL_BATCH: False, MIDDLE_BATCH: False}


def test_kept_rates_equal_fresh_ones_and_a_state_seen_before_costs_no_program_call(monkeypatch):
    dynamics = _dynamics()
    task = dynamics.task
    start = {n: np.asarray(v) for n, v in task.initial.items()}
    moved = after(dynamics, start, Step(move=np.full(dynamics.dims, 0.5)))
    rates = Sensitivities(dynamics)
    base, kept = rates([start, moved, start])
    fresh_base, fresh = sensitivity(dynamics, batch_states([start, moved, start], task.state_names, 3))
    assert np.array_equal(base, fresh_base) and np.array_equal(kept, fresh)
    calls = []
    monkeypatch.setattr(dynamics, "macro", lambda *a: calls.append(a))
    again = rates([moved, start])[1]
    assert calls == [] and np.array_equal(again, fresh[[1, 0]])
