"""The passes over a found plan: tidying keeps only what changes the outcome, cutting drops detours and loops, merging chains steps that commute."""

from __future__ import annotations

import numpy as np

from tamp_mj import load_problem
from tamp_mj.planners.tamp.compiled import cached, task_key
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.plan import Step, after, branch_goal_steps, rollout, same_state, trajectory
from tamp_mj.planners.tamp.planner import _last_plans, plan_task
from tamp_mj.planners.tamp.postprocess import cut_loops, fold_moves, merge_concurrent, shorten, tidy_moves
from tamp_mj.planners.tamp.task import Task

from lights import lights_task


def _dynamics(task: Task) -> Dynamics:
    return cached(("dynamics",) + task_key(task) + (1.0,), lambda: Dynamics(task, 1.0))


def _without(macros, candidates):
    """The plans without macros i..j-1, as whole plans and as branches off the plan."""
    steps = [s for m in macros for s in m]
    bounds = np.cumsum([0] + [len(m) for m in macros])
    plans = [[s for m in macros[:i] + macros[j:] for s in m] for i, j in candidates]
    return steps, plans, [(bounds[i], steps[bounds[j]:]) for i, j in candidates]


def test_cutting_detours_branches_off_the_plan_with_the_verdicts_of_whole_rollouts_and_drops_a_flip_and_its_undoing(tmp_path):
    task = lights_task(tmp_path, "abcd")
    dynamics = _dynamics(task)
    flip = {b.grounded: b for b in task.booleans}
    b, c, d = (Step(booleans=(flip[f"flip___{name}"],)) for name in "bcd")
    macros = [(b,), (c, c), (d,), (b, b), (c,)]  # reaches the goal at its last step; (c, c) and (b, b) undo themselves
    candidates = [(i, j) for i in range(len(macros)) for j in range(i + 1, len(macros) + 1) if j - i < len(macros)]
    steps, plans, branches = _without(macros, candidates)
    expected = rollout(dynamics, task.initial, plans).goal_step
    assert branch_goal_steps(dynamics, task.initial, steps, branches) == expected
    assert 0 < sum(g is not None for g in expected) < len(expected)
    assert shorten(dynamics, task.initial, macros) == [(b,), (d,), (c,)]


def test_a_plan_that_earns_the_reward_before_its_shortest_last_macro_is_judged_without_it_as_a_whole_rollout_says(tmp_path):
    task = lights_task(tmp_path, "abcd")
    dynamics = _dynamics(task)
    flip = {b.grounded: b for b in task.booleans}
    b, c, d = (Step(booleans=(flip[f"flip___{name}"],)) for name in "bcd")
    macros = [(b, c), (d,), (b,)]  # every light is on after d; the last macro turns b off again
    candidates = [(i, j) for i in range(len(macros)) for j in range(i + 1, len(macros) + 1) if j - i < len(macros)]
    steps, plans, branches = _without(macros, candidates)
    expected = rollout(dynamics, task.initial, plans).goal_step
    assert expected[candidates.index((2, 3))] is not None
    assert branch_goal_steps(dynamics, task.initial, steps, branches) == expected


def test_cutting_loops_drops_the_steps_between_two_visits_of_a_state_and_keeps_the_goal_where_it_was(tmp_path):
    task = lights_task(tmp_path, "abcd")
    dynamics = _dynamics(task)
    flip = {b.grounded: b for b in task.booleans}
    b, c, d = (Step(booleans=(flip[f"flip___{name}"],)) for name in "bcd")
    looped = [b, c, c, d, b, b, c]  # c twice and b twice come back to where they started
    assert rollout(dynamics, task.initial, [looped]).goal_step[0] == len(looped)
    assert cut_loops(dynamics, task.initial, looped) == [b, d, c]


def test_a_return_to_a_state_after_the_goal_is_no_loop_to_cut(tmp_path):
    task = lights_task(tmp_path, "abcd")
    dynamics = _dynamics(task)
    flip = {b.grounded: b for b in task.booleans}
    b, c, d = (Step(booleans=(flip[f"flip___{name}"],)) for name in "bcd")
    plan = [b, d, c, c]  # the goal at the third step; the fourth returns to the state before it
    assert rollout(dynamics, task.initial, [plan]).goal_step[0] == 3
    assert cut_loops(dynamics, task.initial, plan) == plan


def test_three_commuting_flips_merge_into_one_step_and_a_repeated_flip_pair_is_dropped_by_tidying(tmp_path):
    task = lights_task(tmp_path, "abcd")
    dynamics = _dynamics(task)
    flips = {b.grounded: b for b in task.booleans}
    steps = [Step(booleans=(flips[f"flip___{name}"],)) for name in "bcd"]
    merged = merge_concurrent(dynamics, task.initial, steps)
    assert len(merged) == 1 and sorted(b.grounded for b in merged[0].booleans) == ["flip___b", "flip___c", "flip___d"]
    # Two flips of b cannot merge (one action set twice): the first two stay apart, the third chains with c and d.
    twice = [steps[0], steps[0], *steps]
    assert len(merge_concurrent(dynamics, task.initial, twice)) == 3
    states, goal = trajectory(dynamics, task.initial, steps)
    assert goal == 3 and same_state(task, states[-1], trajectory(dynamics, task.initial, merged)[0][-1])


def test_tidying_a_found_plan_drops_inserted_no_ops_and_keeps_only_move_components_that_change_the_outcome():
    problem = load_problem(2)
    task = Task.from_model(problem.model, problem.domain_path, problem.instance_path)
    result = plan_task(task, None, 0, {"progress": False, "samples": 32})
    assert result.info["judged"]["success"]
    dynamics = _dynamics(task)
    steps = _last_plans[task_key(task)]
    padded = [Step(np.zeros(dynamics.dims))] + [s for step in steps for s in (step, Step(np.zeros(dynamics.dims)))]
    tidied = tidy_moves(dynamics, task.initial, padded)
    assert len(tidied) == len(steps)
    states, _ = trajectory(dynamics, task.initial, tidied)
    for k, step in enumerate(tidied):
        assert not same_state(task, states[k + 1], states[k])
        for d in np.flatnonzero(step.move) if step.is_move else ():
            zeroed = step.move.copy()
            zeroed[d] = 0.0
            assert not same_state(task, after(dynamics, states[k], Step(zeroed)), states[k + 1])


def test_a_variant_with_a_step_that_changes_nothing_is_unreached_when_idle_steps_fail_and_reached_otherwise(tmp_path):
    task = lights_task(tmp_path, "abcd")
    dynamics = _dynamics(task)
    flip = {b.grounded: b for b in task.booleans}
    steps = [Step(booleans=(flip[f"flip___{name}"],)) for name in "bcd"]
    idle = (0, [Step(), *steps])
    assert branch_goal_steps(dynamics, task.initial, steps, [idle]) == [4]
    assert branch_goal_steps(dynamics, task.initial, steps, [idle], idle_fails=True) == [None]


def _detoured(dynamics, task, steps):
    """The plan with a can put down elsewhere and the arm brought back by the next move: (plan, the move's offset)."""
    moving = [k for k, s in enumerate(steps) if s.is_move and s.move is not None and np.any(s.move)]
    for k, later in zip(moving, moving[1:]):
        if steps[k + 1].is_move:
            continue
        for offset in (0.5, -0.5, 1.0, -1.0, 2.0, -2.0):
            shift = np.zeros(dynamics.dims)
            shift[0] = offset
            detoured = list(steps)
            detoured[later] = Step(steps[later].move - shift, origin=steps[later].origin)
            detoured.insert(k + 1, Step(shift))
            if rollout(dynamics, task.initial, [detoured]).goal_step[0] == len(detoured):
                return detoured
    return None


def _instance_1_plan():
    """Instance 1's task, its dynamics and the steps of jaxplan's plan."""
    problem = load_problem(1)
    task = Task.from_model(problem.model, problem.domain_path, problem.instance_path)
    assert plan_task(task, None, 0, {"progress": False}).info["judged"]["success"]
    return task, _dynamics(task), _last_plans[task_key(task)]


def test_folding_moves_undoes_a_detour_that_puts_a_can_elsewhere_and_brings_the_arm_back():
    task, dynamics, steps = _instance_1_plan()
    detoured = _detoured(dynamics, task, steps)
    assert detoured is not None and len(detoured) == len(steps) + 1
    # The detour is no run of whole macro steps: cutting runs alone cannot remove it.
    assert len(shorten(dynamics, task.initial, [(s,) for s in detoured])) == len(detoured)
    folded = fold_moves(dynamics, task.initial, detoured)
    assert len(folded) <= len(steps)
    assert rollout(dynamics, task.initial, [folded]).goal_step[0] == len(folded)


def test_two_planted_detours_are_both_folded_back_and_the_plan_still_reaches_the_goal():
    task, dynamics, steps = _instance_1_plan()
    once = _detoured(dynamics, task, steps)
    twice = _detoured(dynamics, task, once) if once is not None else None
    assert twice is not None and len(twice) == len(steps) + 2
    folded = fold_moves(dynamics, task.initial, twice)
    assert len(folded) <= len(steps)
    assert rollout(dynamics, task.initial, [folded]).goal_step[0] == len(folded)
