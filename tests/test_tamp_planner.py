"""The 'jaxplan' planner: search on the RDDL model, moves by sampling and JaxPlan's gradient, on every kind of domain."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from tamp_mj import Simulator, load_problem
from tamp_mj.errors import UsageError
from tamp_mj.experiments.closed_loop import run_episode
from tamp_mj.planners.tamp.can_storage_heuristic import CanStorageTransfers
from tamp_mj.planners.tamp.compiled import batch_states
from tamp_mj.planners.tamp.options import TampOptions
from tamp_mj.planners.tamp.planner import plan_task
from tamp_mj.planners.tamp.reward_distance import RewardDistance
from tamp_mj.planners.tamp.task import Task
from tamp_mj.rddl_files import TEST_DOMAIN, TEST_INSTANCE

from lights import lights_task
from macro_rows import random_macro_rows

PACKAGE = Path(__file__).resolve().parent.parent / "tamp_mj" / "planners" / "tamp"

# Small budgets: the tests check behaviour, benchmarks/ measures it.
FAST = {"progress": False, "samples": 32, "jaxplan_iterations": 3}

def _task(problem) -> Task:
    return Task.from_model(problem.model, problem.domain_path, problem.instance_path)


def test_the_planner_runs_with_the_reference_planner_made_unavailable_and_plans_instance_2_deterministically():
    script = textwrap.dedent(f"""
        import json, sys
        sys.modules["tamp_mj.planners.reference"] = None  # importing it now raises ImportError
        from tamp_mj import Simulator, load_problem
        from tamp_mj.planners import get_planner
        problem = load_problem(2)
        plan = get_planner("jaxplan")
        first = plan(problem, None, 7, {FAST!r})
        second = plan(problem, None, 7, {FAST!r})
        simulator = Simulator(problem)
        rewards = [simulator.step(action).reward for action in first.actions]
        print(json.dumps({{"rewards": rewards, "same": first.actions == second.actions, "info": first.info}}, default=str))
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=900,
                          cwd=PACKAGE.parents[2])
    assert done.returncode == 0, done.stderr[-3000:]
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert out["rewards"][-1] == 1.0 and sum(out["rewards"]) == 1.0
    assert out["same"], "the same seed must give the same plan"
    info = out["info"]
    assert info["success"] and info["judged"]["success"] and info["steps"] == len(out["rewards"])
    assert info["search"]["expanded"] > 0 and info["time_to_first_plan"] > 0
    # A deterministic model: the whole-plan JaxPlan stage cannot raise the exact return, so 'auto' skips it.
    assert info["jaxplan"] == {"ran": False, "kept": "search", "setting": "auto"}
    assert sum(info["moves_by_origin"].values()) >= 1


def test_no_module_of_the_planner_imports_the_reference_planner():
    for path in PACKAGE.glob("*.py"):
        tree = ast.parse(path.read_text())
        imported = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
        imported += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
        assert not any("reference" in (m or "") for m in imported), path.name


def test_only_the_can_storage_heuristic_names_can_storage_fluents():
    names = ("on-shelf", "holding", "working-shelf", "x_position", "y_position", "pick-up", "put-down",
             "change-shelf", "extend-to-shelf", "retract-off-shelf", "move_x", "move_y", "MIN_Y", "SAFE_POSITION")
    for path in PACKAGE.glob("*.py"):
        if path.name == "can_storage_heuristic.py":
            continue
        text = path.read_text()
        assert not [n for n in names if n in text], path.name


def test_the_test_domain_is_solved_and_without_snapping_onto_its_goal_corner_it_is_not_solved_in_the_same_budget():
    task = Task.load(TEST_DOMAIN, TEST_INSTANCE)
    result = plan_task(task, None, 0, {**FAST, "max_expansions": 20})
    assert result.info["judged"]["success"]
    assert result.info["search"]["heuristic"] == "reward"
    with pytest.raises(Exception, match="no plan"):
        plan_task(task, None, 0, {**FAST, "max_expansions": 20, "snap": False})


def test_a_domain_without_real_actions_is_planned_and_concurrent_steps_are_merged(tmp_path):
    task = lights_task(tmp_path, "abc")
    merged = plan_task(task, None, 0, FAST)
    assert merged.actions == [{"flip___b": True, "flip___c": True}]
    assert merged.info["merged_steps"] == 1 and merged.info["judged"]["success"]
    sequential = plan_task(task, None, 0, {**FAST, "merge": False})
    assert sorted(map(tuple, sequential.actions)) == [("flip___b",), ("flip___c",)]


def test_the_concurrent_can_storage_domain_is_planned_in_merged_steps_that_still_count_their_moves():
    from tamp_mj.planners.tamp.planner import plan_jaxplan

    problem = load_problem(2, "concurrent")
    result = plan_jaxplan(problem, None, 0, FAST)
    info = result.info
    assert info["judged"]["success"] and info["merged_steps"] > 0
    assert len(result.actions) < len(plan_jaxplan(load_problem(2), None, 0, FAST).actions)
    assert sum(info["moves_by_origin"].values()) >= 1


def test_the_reward_distance_counts_the_cans_off_the_fullest_shelf():
    problem = load_problem(1)  # s1: c0 c3; s2: c1 c2 c4
    task = _task(problem)
    h = RewardDistance(task)
    assert h(batch_states([task.initial], task.state_names, 1))[0] == 2.0
    moved = problem.initial.to_fluents(problem.shelves, problem.cans)
    moved["on-shelf"][0] = [False, True]
    assert h(batch_states([moved], task.state_names, 1))[0] == 1.0


def test_the_reward_distance_of_the_test_domain_is_the_normalised_gap_to_the_corner():
    task = Task.load(TEST_DOMAIN, TEST_INSTANCE)
    h = RewardDistance(task)
    states = [{"x_position_a": np.array(x), "y_position_a": np.array(y)} for x, y in ((0.0, 0.0), (10.0, 5.0), (10.0, 10.0))]
    assert list(h(batch_states(states, task.state_names, 3))) == [2.0, 0.5, 0.0]


def test_the_can_storage_heuristic_is_zero_at_the_goal_and_counts_the_steps_of_one_transfer():
    problem = load_problem(0)
    task = _task(problem)
    h = CanStorageTransfers(task)
    goal = problem.initial.to_fluents(problem.shelves, problem.cans)
    goal["on-shelf"][:] = [[False, True]] * len(problem.cans)
    values = h(batch_states([task.initial, goal], task.state_names, 2))
    # Off the shelves in front of s1 with c0 to move: extend, move, pick up, retract, change shelf, extend, put down.
    assert list(values) == [7.0, 0.0]


def test_options_are_checked_by_name_type_and_range():
    assert TampOptions.from_mapping({"samples": "16", "jaxplan": "false"}).samples == 16
    assert TampOptions.from_mapping({"jaxplan": False}).jaxplan == "false"  # a bool names the choice
    with pytest.raises(UsageError, match="jaxplan: must be one of auto, true, false"):
        TampOptions.from_mapping({"jaxplan": "sometimes"})
    with pytest.raises(UsageError, match="bogus"):
        TampOptions.from_mapping({"bogus": 1})
    with pytest.raises(UsageError, match="samples"):
        TampOptions.from_mapping({"samples": 0})
    with pytest.raises(UsageError, match="jaxplan_init"):
        TampOptions.from_mapping({"jaxplan_init": "warm"})


def test_the_stochastic_model_is_searched_on_its_most_likely_outcome():
    problem = load_problem(0, "stochastic")
    task = _task(problem)
    assert task.stochastic
    from tamp_mj.planners.tamp.dynamics import Dynamics

    dynamics = Dynamics(task, 1.0)
    start = dict(task.initial)
    nxt, _ = dynamics.step(batch_states([start], task.state_names, 1), np.array([[2.5, 0.0]]),
                           {n: np.zeros((1,) + task.action_shape(n), bool) for n in dynamics.boolean_names})
    assert float(nxt["x_position_a"][0]) == 2.5  # Normal(2.5, 1) -> 2.5


def test_in_a_stochastic_model_jaxplan_optimises_the_whole_plan_and_reports_what_it_kept():
    from tamp_mj.planners.tamp.planner import plan_jaxplan

    info = plan_jaxplan(load_problem(2, "stochastic"), None, 0, {**FAST, "reuse": False}).info["jaxplan"]
    assert info["ran"] and info["iterations"] == 3 and info["seconds_per_iteration"] > 0
    assert 0 <= info["best_iteration"] < 3 and isinstance(info["iteration0_reached_goal"], bool)
    assert info["kept"] in ("search", "jaxplan")
    assert info["moves_from_optimizer"] == (info["moves"] if info["kept"] == "jaxplan" else 0)


def test_closed_loop_in_the_stochastic_domain_reaches_the_goal_replanning_every_step():
    episode = run_episode({"planner": "jaxplan", "instance": 2, "domain": "stochastic", "seed": 3, "replan": 1,
                           "samples": 32, "jaxplan_iterations": 3})
    assert episode["success"], episode
    assert episode["plans"] == episode["steps"]  # one plan per executed step: it never stalled


def test_a_plan_found_by_the_planner_is_executed_by_the_exact_simulator_step_by_step():
    from tamp_mj.planners.tamp.planner import plan_jaxplan

    problem = load_problem(2)
    result = plan_jaxplan(problem, None, 0, FAST)
    simulator = Simulator(problem)
    transitions = [simulator.step(action, strict=True) for action in result.actions]
    assert transitions[-1].goal_reached and not any(t.goal_reached for t in transitions[:-1])


def test_crowded_layouts_are_planned_with_the_reference_planner_unavailable_and_executed_in_physics_consistently():
    script = textwrap.dedent("""
        import json, sys, tempfile
        from pathlib import Path
        sys.modules["tamp_mj.planners.reference"] = None  # importing it now raises ImportError
        from tamp_mj import load_problem
        from tamp_mj.episode import ExecutorWorld, run_episode
        from tamp_mj.generator import SPACE, GeneratorSpec, generate_instance
        from tamp_mj.planners import get_planner
        plan = get_planner("jaxplan")
        folder = Path(tempfile.mkdtemp())
        layouts = {"4 shelves x 8 cans": (1, GeneratorSpec(n_shelves=4, n_cans=8)),
                   "touching on edges": (0, SPACE["touching on edges"])}
        out = {}
        for name, (seed, spec) in layouts.items():
            # Both in one file, one after the other: the planner must not take the second for the first.
            problem = load_problem(generate_instance(seed, folder / "crowded.rddl", spec))
            result = plan(problem, None, 0, {"progress": False, "time_limit": 120})
            episode = run_episode(ExecutorWorld.build(problem), lambda state, calls: result, horizon=problem.horizon)
            out[name] = {"success": result.info["success"], "steps": len(result.actions),
                         "executed": len(episode.steps), "goal": episode.goal_reached,
                         "consistent": sum(step.consistent for step in episode.steps)}
        print(json.dumps(out))
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=900,
                          cwd=PACKAGE.parents[2], env={**__import__("os").environ, "MUJOCO_GL": "egl"})
    assert done.returncode == 0, done.stderr[-3000:]
    out = json.loads(done.stdout.strip().splitlines()[-1])
    for name, run in out.items():
        assert run["success"] and run["goal"], (name, run)
        assert run["executed"] == run["steps"] == run["consistent"], (name, run)


def test_a_search_out_of_time_raises_a_planning_error_carrying_what_it_spent_and_stops_within_a_second():
    from tamp_mj.errors import PlanningError

    task = _task(load_problem(str(PACKAGE.parents[2] / "tests" / "data" / "tight_3x3.rddl")))
    with pytest.raises(PlanningError, match="time limit") as failure:
        # tight_3x3 takes the search about a second warm (seed 0: 82 states in two attempts): a fifth is well short of a plan.
        plan_task(task, None, 0, {"progress": False, "time_limit": 0.2})
    info = failure.value.info
    assert info["search"]["stopped"] == "time limit of 0.2 s reached" and info["search"]["expanded"] > 0
    assert 0.2 <= info["search"]["seconds"] < 1.2
    assert info["proposer"]["sampled"] > 0


def test_where_sampling_finds_every_move_the_gradient_is_never_run_nor_the_relaxed_model_compiled():
    from tamp_mj.planners.tamp.compiled import cached, task_key

    task = _task(load_problem(1))
    result = plan_task(task, None, 0, {"progress": False})
    assert result.info["success"] and result.info["proposer"]["refined"] == 0
    assert result.info["proposer"]["gradient_iterations"] == 0 and "gradient" not in result.info["moves_by_origin"]
    dynamics = cached(("dynamics",) + task_key(task) + (1.0,), lambda: None)
    assert dynamics._relaxed is None


def test_instances_with_the_same_object_counts_share_programs_that_give_each_its_own_exact_steps(tmp_path):
    from tamp_mj.generator import GeneratorSpec, generate_instance
    from tamp_mj.planners.tamp import compiled, dynamics

    spec = GeneratorSpec(n_shelves=2, n_cans=3)
    first, second = (_task(load_problem(generate_instance(seed, tmp_path / f"g{seed}.rddl", spec))) for seed in (0, 1))
    shared = (dynamics.Dynamics(first, 1.0), dynamics.Dynamics(second, 1.0))[1]
    assert shared._programs is not shared
    rng = np.random.default_rng(0)
    states, moves, booleans = random_macro_rows(second, shared, 64, rng)
    has_boolean = rng.random(64) < 0.7
    dynamics._programs.clear()
    compiled._steps.clear()
    own = dynamics.Dynamics(second, 1.0)
    assert own._programs is own
    for a, b in zip(shared.macro(states, moves, booleans, has_boolean), own.macro(states, moves, booleans, has_boolean)):
        for name in (a if isinstance(a, dict) else {"": a}):
            assert np.array_equal(a[name] if name else a, b[name] if name else b)
