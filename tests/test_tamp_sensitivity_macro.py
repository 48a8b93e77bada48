"""Rates read off a macro batch the search runs anyway: the batch's own rows, and the rates a call alone computes."""

from __future__ import annotations

import jax
import numpy as np

from macro_rows import random_macro_rows
from tamp_mj import load_problem
from tamp_mj.planners.tamp.compiled import batch_states, cached, task_key
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.plan import Step, after
from tamp_mj.planners.tamp.sensitivity import Sensitivities, sensitivity
from tamp_mj.planners.tamp.task import Task


def test_a_macro_batch_with_probe_rows_gives_its_own_rows_and_keeps_the_rates_a_call_alone_computes(monkeypatch):
    problem = load_problem(1)
    task = Task.from_model(problem.model, problem.domain_path, problem.instance_path)
    dynamics = cached(("dynamics",) + task_key(task) + (1.0,), lambda: Dynamics(task, 1.0))
    start = {n: np.asarray(v) for n, v in task.initial.items()}
    moved = after(dynamics, start, Step(move=np.full(dynamics.dims, 0.5)))
    fresh_base, fresh = sensitivity(dynamics, batch_states([moved, start], task.state_names, 2))
    states, moves, booleans = random_macro_rows(task, dynamics, 9, np.random.default_rng(3))
    has_boolean = np.ones(9, bool)
    rates = Sensitivities(dynamics)
    got = rates.macro(states, moves, booleans, has_boolean, [start, moved, start])
    expected = dynamics.macro(states, moves, booleans, has_boolean)
    assert all(np.array_equal(a, b) for a, b in zip(jax.tree_util.tree_leaves(got), jax.tree_util.tree_leaves(expected)))
    calls = []
    monkeypatch.setattr(dynamics, "macro", lambda *a: calls.append(a))
    base, kept = rates([moved, start])
    assert calls == [] and np.array_equal(base, fresh_base) and np.array_equal(kept, fresh)
