"""The jaxplan search on crowded layouts: where the plain search stalls, a diversified restart plans them."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from tamp_mj import load_problem
from tamp_mj.generator import GeneratorSpec, generate_instance
from tamp_mj.planners import get_planner
from tamp_mj.planners.tamp.compiled import batch_states, cached, task_key
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.frozen import frozen_entries, real_entries
from tamp_mj.planners.tamp.sensitivity import sensitivity
from tamp_mj.planners.tamp.plan import Step, after
from tamp_mj.planners.tamp.can_storage_heuristic import CanStorageTransfers
from tamp_mj.planners.tamp.planner import plan_task
from tamp_mj.planners.tamp.reward_distance import RewardDistance
from tamp_mj.planners.tamp.search import Attempt, Node, Search
from tamp_mj.planners.tamp.task import Task

ROOT = Path(__file__).resolve().parent.parent

# A generated 4 x 10 layout whose target shelf fills from the front when every can is put down where the arm
# enters: the plain search stalls with the last can held and no way in (measured: seed 6 of the generator).
CROWDED = (6, GeneratorSpec(n_shelves=4, n_cans=10))

PLAN_AND_EXECUTE = textwrap.dedent("""
    import json, sys
    sys.modules["tamp_mj.planners.reference"] = None  # importing it now raises ImportError
    from tamp_mj import load_problem
    from tamp_mj.episode import ExecutorWorld, run_episode
    from tamp_mj.planners import get_planner
    problem = load_problem(sys.argv[1])
    result = get_planner("jaxplan")(problem, None, 0, {"progress": False, "time_limit": 120})
    world = ExecutorWorld.build(problem, arm="gantry")
    episode = run_episode(world, lambda state, calls: result, horizon=problem.horizon)
    print(json.dumps({"success": result.info["success"], "steps": len(result.actions),
                      "attempts": result.info["search"]["attempts"], "executed": len(episode.steps),
                      "goal": episode.goal_reached, "consistent": sum(step.consistent for step in episode.steps)}))
""")


def _task(problem) -> Task:
    return Task.from_model(problem.model, problem.domain_path, problem.instance_path)


def _dynamics(task: Task) -> Dynamics:
    return cached(("dynamics",) + task_key(task) + (1.0,), lambda: Dynamics(task, 1.0))


def test_a_crowded_4x10_layout_is_planned_no_longer_than_the_reference_and_executed_in_physics(tmp_path):
    seed, spec = CROWDED
    path = generate_instance(seed, tmp_path / "crowded.rddl", spec)
    reference = get_planner("reference")(load_problem(path), None, 0, {})
    done = subprocess.run([sys.executable, "-c", PLAN_AND_EXECUTE, str(path)], capture_output=True, text=True,
                          timeout=600, cwd=ROOT, env={**__import__("os").environ, "MUJOCO_GL": "egl"})
    assert done.returncode == 0, done.stderr[-3000:]
    run = json.loads(done.stdout.strip().splitlines()[-1])
    assert run["attempts"][-1]["stopped"] == "goal", run["attempts"]
    assert run["success"] and run["goal"], run
    assert run["executed"] == run["steps"] == run["consistent"], run
    assert run["steps"] <= len(reference.actions), (run["steps"], len(reference.actions))


def test_without_restarts_or_spreading_the_search_is_one_plain_attempt_that_spends_its_budget_on_the_crowded_layout(tmp_path):
    from tamp_mj.errors import PlanningError

    seed, spec = CROWDED
    task = _task(load_problem(generate_instance(seed, tmp_path / "crowded.rddl", spec)))
    with pytest.raises(PlanningError) as failure:
        # One state per batch on plateaus too: widening there alone gets through this layout within the budget.
        plan_task(task, None, 0, {"progress": False, "restarts": False, "spread_first": False, "plateau_batch": 1,
                                  "max_expansions": 60})
    search = failure.value.info["search"]
    assert search["attempts"] == [{"stopped": "budget", "steps": None}]
    assert search["stopped"] == "budget spent (60 expansions)"


def test_attempt_0_breaks_ties_by_fewer_steps_then_the_farthest_placement_and_later_attempts_spread_then_at_random():
    attempts = [Attempt(i, 0, None, True) for i in range(7)]
    assert all(a.spreads for a in attempts)
    assert [a.randomised for a in attempts] == [False] + [True] * 6
    plain_first = [Attempt(i, 0, None, False, None) for i in range(3)]
    assert [(a.spreads, a.randomised, a.commit) for a in plain_first] == [(False, False, None), (True, True, None),
                                                                        (True, True, None)]
    node = Node({}, 5, 1.0, None, (), displacement=2.0)
    # Attempt 0: fewer steps, then the farthest placement (none in a plain one); later ones: the farthest, then at random.
    assert attempts[0].tie(node) == (5.0, -2.0) and plain_first[0].tie(node) == (5.0, 0.0)
    assert attempts[1].tie(node)[0] == -2.0 and 0.0 <= attempts[1].tie(node)[1] < 1.0


def test_attempts_after_the_first_two_commit_to_each_alternative_once_then_every_other_time_to_the_closest():
    order = [2, 0, 1]  # alternatives, cheapest at the start first
    assert [Search._committed_to(i, order, {}) for i in range(6)] == [None, None, 0, 1, 2, 0]
    lowest = {2: 5.0, 0: 9.0, 1: 2.0}
    # From attempt 6 on, the even ones go to the alternative that came closest (1), the odd ones on in turn.
    assert [Search._committed_to(i, order, lowest) for i in range(5, 10)] == [0, 1, 2, 1, 1]
    assert Search._committed_to(6, order, {0: 2.0, 1: 2.0}) == 0  # the cheaper at the start among equals
    assert Search._committed_to(4, None, lowest) is None


def test_both_heuristics_give_one_alternative_per_shelf_whose_least_is_h():
    problem = load_problem(1)  # s1: c0 c3; s2: c1 c2 c4
    task = _task(problem)
    states = batch_states([task.initial], task.state_names, 1)
    distance, transfers = RewardDistance(task), CanStorageTransfers(task)
    assert distance.alternatives(states).tolist() == [[3.0, 2.0]]  # cans not on s1, not on s2
    assert transfers.alternatives(states).shape == (1, 2)
    assert transfers.alternatives(states).min(axis=1) == transfers(states)
    assert transfers.alternatives(states)[0, 1] < transfers.alternatives(states)[0, 0]


def test_the_reward_distance_has_no_alternatives_where_the_goal_is_no_exists():
    from tamp_mj.rddl_files import TEST_DOMAIN, TEST_INSTANCE

    task = Task.load(TEST_DOMAIN, TEST_INSTANCE)  # the goal: a corner reached
    assert RewardDistance(task).alternatives(batch_states([task.initial], task.state_names, 1)) is None


def test_an_easy_instance_is_solved_by_the_first_attempt_and_the_anytime_window_keeps_the_shortest_plan():
    task = _task(load_problem(1))
    plain = plan_task(task, None, 0, {"progress": False})
    assert plain.info["search"]["attempts"] == [{"stopped": "goal", "steps": plain.info["search"]["steps"]}]
    anytime = plan_task(task, None, 0, {"progress": False, "improve": 2.0})
    attempts = anytime.info["search"]["attempts"]
    assert len(attempts) >= 2 and attempts[0] == plain.info["search"]["attempts"][0]
    # Later attempts are bounded by the best plan: they find a shorter one or none.
    assert all(a["steps"] is None or a["steps"] < attempts[0]["steps"] for a in attempts[1:])
    assert anytime.info["success"] and anytime.info["search"]["steps"] == min(a["steps"] for a in attempts if a["steps"])


def test_putting_a_can_down_freezes_its_position_and_retracting_the_arm_freezes_only_depths():
    problem = load_problem(0)
    task = _task(problem)
    dynamics = _dynamics(task)
    plan = get_planner("jaxplan")(problem, None, 0, {"progress": False})
    names = [n for n in dynamics.real_states for _ in range(int(np.prod(np.shape(task.initial[n]))))]
    state, frozen_by = {k: np.asarray(v) for k, v in task.initial.items()}, {}
    for action in plan.actions:
        step = _step(dynamics, action)
        nxt = after(dynamics, state, step)
        before, later = (batch_states([s], task.state_names, 1) for s in (state, nxt))
        for boolean in step.booleans:
            frozen_by[boolean.name] = {names[i] for i in np.flatnonzero(frozen_entries(sensitivity(dynamics, before)[1], sensitivity(dynamics, later)[1])[0])}
        state = nxt
    # A move carries a held can; once put down, no move does.
    assert frozen_by["put-down"] == {"x_position_c", "y_position_c"}
    # Off the shelf, the arm's depth no longer moves (retracting sets it, whatever a move did before).
    assert frozen_by["retract-off-shelf"] <= {"y_position_a", "y_position_c"} and "y_position_a" in frozen_by["retract-off-shelf"]
    assert frozen_by["extend-to-shelf"] == set()
    assert real_entries(dynamics, batch_states([state], task.state_names, 1)).shape == (1, len(names))


def _step(dynamics: Dynamics, action) -> Step:
    """A grounded action of the plan as the planner's Step."""
    task = dynamics.task
    lifted = task.lifted(action)
    booleans = tuple(b for b in task.booleans if bool(np.asarray(lifted[b.name])[b.index]))
    move = dynamics.flatten({n: lifted[n] for n, _ in dynamics.layout})
    return Step(move if np.any(move) else None, booleans)


def test_once_plateau_expansions_bring_no_better_h_the_search_expands_plateau_batch_states_together(monkeypatch):
    task = _task(load_problem(str(ROOT / "tests" / "data" / "tight_3x3.rddl")))
    sizes: list[int] = []
    stage = Search._stage
    monkeypatch.setattr(Search, "_stage", lambda self, name, nodes, deadline: sizes.append(len(nodes))
                        or stage(self, name, nodes, deadline))
    plan_task(task, None, 0, {"progress": False, "plateau": 10**6})
    assert set(sizes) == {1}
    sizes.clear()
    plan_task(task, None, 0, {"progress": False})
    # The first expansions descend (one state each); tight_3x3's plateaus then take two at a time.
    assert sizes[:3] == [1, 1, 1] and 2 in sizes and max(sizes) == 2
