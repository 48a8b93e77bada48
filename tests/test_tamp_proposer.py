"""The move proposer's cheap stage: sampled moves judged in the exact model, two kept per boolean."""

from __future__ import annotations

import numpy as np

from tamp_mj import load_problem
from tamp_mj.planners.tamp.compiled import batch_states, cached, state_row, task_key
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.proposer import MoveProposer
from tamp_mj.planners.tamp.task import Task


def _extended_at_instance_1():
    """Instance 1's task, its dynamics, and the state after extending the arm into the working shelf."""
    problem = load_problem(1)
    task = Task.from_model(problem.model, problem.domain_path, problem.instance_path)
    dynamics = cached(("dynamics",) + task_key(task) + (1.0,), lambda: Dynamics(task, 1.0))
    extend = next(b for b in task.booleans if b.name == "extend-to-shelf")
    booleans = {n: np.zeros((1,) + task.action_shape(n), bool) for n in dynamics.boolean_names}
    booleans[extend.name][(0,) + extend.index] = True
    works, nxt, _, _, _ = dynamics.macro(batch_states([task.initial], task.state_names, 1), np.zeros((1, dynamics.dims)),
                                         booleans, np.ones(1, bool))
    assert works[0]
    return task, dynamics, state_row(nxt, 0)


def test_a_pick_up_gets_its_shortest_working_move_and_the_working_one_farthest_from_it():
    task, dynamics, state = _extended_at_instance_1()
    pick_ups = [b for b in task.booleans if b.name == "pick-up"]
    proposer = MoveProposer(dynamics, 64, 0, 1 / 3, 0.02, 10.0, 0.05, 3, np.random.default_rng(0))
    rows = [(b, moves) for b, moves in zip(pick_ups, proposer.sample([(state, b) for b in pick_ups])) if moves]
    assert rows, "some can on the working shelf can be picked up"
    assert all(len(moves) <= 2 for _, moves in rows)
    pairs = [moves for _, moves in rows if len(moves) == 2]
    assert pairs, "a request with several working samples keeps two"
    for shortest, farthest in pairs:
        assert np.abs(shortest.move).sum() <= np.abs(farthest.move).sum()
        assert np.abs(shortest.move - farthest.move).sum() > 1e-6
    # Both are moves after which the pick-up acts in the exact model.
    judged = [(b, p) for b, moves in rows for p in moves]
    booleans = {n: np.zeros((len(judged),) + task.action_shape(n), bool) for n in dynamics.boolean_names}
    for i, (b, _) in enumerate(judged):
        booleans[b.name][(i,) + b.index] = True
    works = dynamics.macro(batch_states([state] * len(judged), task.state_names, len(judged)),
                           np.stack([p.move for _, p in judged]), booleans, np.ones(len(judged), bool))[0]
    assert works.all()


def test_a_sampled_proposal_carries_the_outcome_of_its_macro_step_run_alone_bit_for_bit():
    task, dynamics, state = _extended_at_instance_1()
    pick_ups = [b for b in task.booleans if b.name == "pick-up"]
    proposer = MoveProposer(dynamics, 64, 0, 1 / 3, 0.02, 10.0, 0.05, 3, np.random.default_rng(0))
    judged = [(b, p) for b, moves in zip(pick_ups, proposer.sample([(state, b) for b in pick_ups], variants=True))
              for p in moves]
    assert {p.source for _, p in judged} == {"sampling", "snapping"}
    for b, proposal in judged:
        booleans = {n: np.zeros((1,) + task.action_shape(n), bool) for n in dynamics.boolean_names}
        booleans[b.name][(0,) + b.index] = True
        _, nxt, reward, _, _ = dynamics.macro(batch_states([state], task.state_names, 1), proposal.move[None], booleans,
                                              np.ones(1, bool))
        after, earned = proposal.outcome
        assert earned == float(reward[0])
        assert all(np.array_equal(after[n], nxt[n][0]) for n in task.state_names)
