"""Exact steps kept by state and step: the same trajectories as run afresh, each step run once."""

from __future__ import annotations

import numpy as np

from tamp_mj import load_problem
from tamp_mj.planners.tamp.compiled import cached, task_key
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.plan import KnownSteps, Step, branch_goal_steps, trajectory
from tamp_mj.planners.tamp.task import Task


def instance1_plan():
    """Instance 1's dynamics, its initial state and a three-step plan: a move, a boolean action, another move."""
    problem = load_problem(1)
    task = Task.from_model(problem.model, problem.domain_path, problem.instance_path)
    dynamics = cached(("dynamics",) + task_key(task) + (1.0,), lambda: Dynamics(task, 1.0))
    start = {n: np.asarray(v) for n, v in task.initial.items()}
    plan = [Step(move=np.full(dynamics.dims, 0.25)), Step(booleans=(task.booleans[0],)), Step(move=np.full(dynamics.dims, -0.5))]
    return task, dynamics, start, plan


def counted_steps(monkeypatch, dynamics) -> list:
    """The calls to `dynamics.step` from now on, as a list that grows with each."""
    calls = []
    step = dynamics.step
    monkeypatch.setattr(dynamics, "step", lambda *a: calls.append(a) or step(*a))
    return calls


def test_known_steps_give_the_fresh_trajectory_bit_for_bit_and_run_a_step_seen_before_no_more(monkeypatch):
    task, dynamics, start, plan = instance1_plan()
    fresh, fresh_goal = trajectory(dynamics, start, plan)
    known = KnownSteps(dynamics)
    first, goal = trajectory(dynamics, start, plan, known)
    assert goal == fresh_goal
    assert all(np.array_equal(a[n], b[n]) for a, b in zip(first, fresh) for n in task.state_names)
    calls = counted_steps(monkeypatch, dynamics)
    # A plan that differs from the first in its last step only runs that step.
    changed = plan[:2] + [Step(move=np.full(dynamics.dims, 0.5))]
    again, _ = trajectory(dynamics, start, changed, known)
    assert len(calls) == 1 and all(a is b for a, b in zip(again[:3], first[:3]))


def test_the_plan_a_branch_rollout_runs_beside_its_branches_is_known_afterwards_bit_for_bit(monkeypatch):
    task, dynamics, start, plan = instance1_plan()
    fresh, _ = trajectory(dynamics, start, plan)
    known = KnownSteps(dynamics)
    branch_goal_steps(dynamics, start, plan, [(len(plan), [])], known=known)
    calls = counted_steps(monkeypatch, dynamics)
    kept, _ = trajectory(dynamics, start, plan, known)
    assert not calls
    assert all(np.array_equal(a[n], b[n]) for a, b in zip(kept, fresh) for n in task.state_names)
