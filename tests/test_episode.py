"""The one episode loop: every world, every stop, and a mid-run failure that keeps the steps and says why."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from bumps import bumped_before_replanning
from physics_faults import blow_up_after, poison_a_can

from tamp_mj import PhysicsError, PlanningError, run
from tamp_mj import actions as A
from tamp_mj.episode import (
    ExecutorWorld,
    SimulatorWorld,
    Stop,
    run_episode,
    state_fluents,
)
from tamp_mj.executor import Executor
from tamp_mj.planners import PlanResult
from tamp_mj.planners.reference import plan_reference, reference_plan

HAND_PLAN = [A.extend(), A.move(2, 0), A.move(0, 1), A.pick_up("c0"), A.retract(), A.change_shelf("s1", "s2"), A.extend(), A.put_down("c0")]


def fixed(actions):
    return lambda state, plans: PlanResult("fixed", list(actions), 0.0)


def one_at_a_time(actions):
    """With replan=1: plan number i is what is left of the plan after its first i steps."""
    return lambda state, plans: PlanResult("fixed", list(actions[plans:]), 0.0)


def test_the_simulator_and_the_executor_worlds_reach_the_goal_with_the_same_steps(instance0):
    episodes = [run_episode(world, fixed(HAND_PLAN), horizon=200) for world in (SimulatorWorld(instance0), ExecutorWorld.build(instance0))]
    for episode in episodes:
        assert episode.stop is Stop.GOAL and episode.goal_reached and len(episode.steps) == 8
        assert all(step.consistent for step in episode.steps) and episode.steps[-1].reward == 1.0
    exact, physical = episodes[0].steps[-1], episodes[1].steps[-1]
    assert exact.state.goal_reached() and physical.state.goal_reached()  # physics read back through the abstraction
    assert physical.state.cans["c0"].shelf == exact.state.cans["c0"].shelf == "s2"


def test_an_open_loop_plan_that_ends_early_stops_because_the_plan_ended(instance0):
    episode = run_episode(SimulatorWorld(instance0), fixed(HAND_PLAN[:3]), horizon=200)
    assert episode.stop is Stop.PLAN_ENDED and len(episode.steps) == 3 and len(episode.plans) == 1


def test_replanning_every_k_steps_stops_at_the_horizon_with_one_plan_per_chunk(instance0):
    episode = run_episode(SimulatorWorld(instance0), fixed([A.move(0.5, 0)] * 3), horizon=10, replan=2)
    assert episode.stop is Stop.HORIZON and len(episode.steps) == 10 and len(episode.plans) == 5
    assert [p.from_step for p in episode.plans] == [0, 2, 4, 6, 8]


def test_a_planner_that_fails_mid_run_stops_the_episode_keeping_the_steps(instance0):
    def plan(state, plans):
        if plans == 3:
            raise PlanningError("no plan from here")
        return plan_reference(instance0, state, 0, {})

    episode = run_episode(SimulatorWorld(instance0), plan, horizon=200, replan=1)
    assert episode.stop is Stop.PLANNER_FAILED and len(episode.steps) == 3
    assert "after 3 steps" in episode.reason and "no plan from here" in episode.reason


def test_a_disagreement_found_before_replanning_replaces_the_steps_verdict_and_goes_on_unless_told_to_stop(instance0):
    for stop_at_mismatch in (False, True):
        late = []
        world = ExecutorWorld(bumped_before_replanning(3)(instance0))
        episode = run_episode(world, one_at_a_time(HAND_PLAN), horizon=200, replan=1, stop_at_mismatch=stop_at_mismatch, on_late=late.append)
        assert [step.index for step in late] == [2] and late[0] is episode.steps[2]
        assert episode.steps[2].record is world.executor.records[2] and not episode.steps[2].consistent
        assert [m.when for m in episode.steps[2].record.mismatches] == ["before replanning"]
        if stop_at_mismatch:
            assert episode.stop is Stop.MISMATCH and len(episode.steps) == 3 and "before replanning" in episode.reason
        else:
            assert episode.stop is Stop.GOAL and [s.consistent for s in episode.steps] == [True, True, False] + [True] * 5


def test_a_can_pushed_into_another_before_replanning_stops_for_no_state_with_the_step_marked_inconsistent(instance0):
    world = ExecutorWorld(bumped_before_replanning(1, units=-3.0)(instance0))
    episode = run_episode(world, one_at_a_time(HAND_PLAN), horizon=200, replan=1)
    assert episode.stop is Stop.NO_STATE and "c2 overlaps c1" in episode.reason
    assert len(episode.steps) == 1 and not episode.steps[0].consistent


def test_the_exact_world_never_disagrees_with_itself_when_rechecked(instance0):
    world = SimulatorWorld(instance0)
    step = world.step(HAND_PLAN[0])
    assert world.recheck(step) is step


def test_state_fluents_name_every_grounded_state_fluent_in_rddl_notation(instance0):
    values = SimulatorWorld(instance0).fluents()
    assert values["on-shelf(c0, s1)"] is True and values["on-shelf(c0, s2)"] is False
    assert values["x_position_c(c1)"] == 4.0 and values["y_position_a"] == instance0.safe_y
    assert len(values) == 3 * 2 + 3 + 2 + 2 + 3 + 3
    assert state_fluents(instance0, {"on-shelf": np.ones((3, 2), bool), **{k: np.zeros(3) for k in ("holding", "x_position_c", "y_position_c")},
                                     "working-shelf": np.array([True, False]), "x_position_a": 1.0, "y_position_a": 2.0})["on-shelf(c2, s2)"] is True


def test_a_blow_up_mid_run_gives_the_simulated_time_and_names_the_body(instance0, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warning to MUJOCO_LOG.TXT in the working directory
    executor = Executor(instance0)
    for action in HAND_PLAN[:4]:
        executor.step(action)
    elapsed = executor.data.time
    poison_a_can(executor)
    with pytest.raises(PhysicsError) as raised:
        executor.step(HAND_PLAN[4])
    message = str(raised.value)
    begins, ends = (float(t) for t in re.search(r"t = ([0-9.]+)-([0-9.]+) s", message).groups())
    assert elapsed <= begins < ends <= begins + 0.011, message  # MuJoCo's own clock restarted at 0
    assert executor.data.time < 0.011
    assert "step 4 (retract-off-shelf)" in message and "body can_c1" in message


def test_a_planner_failing_mid_run_writes_the_summary_and_report_with_the_reason_and_exits_1(monkeypatch, tmp_path, capsys):
    def planner(problem, state, seed, options):
        planner.calls += 1
        if planner.calls == 4:
            raise PlanningError("reference planner: no target shelf works")
        return plan_reference(problem, state, seed, {})

    planner.calls = 0
    monkeypatch.setattr(run, "get_planner", lambda name: planner)
    status = run.main(["instance=0", "replan=1", "render=false", f"out={tmp_path}"])
    out = capsys.readouterr().out
    assert status == 1
    assert "goal reached: no" in out and "the planner failed after 3 steps" in out and "steps: 3" in out
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["stop"] == "planner_failed" and "no target shelf works" in report["stopped_because"]
    assert report["steps"] == len(report["records"]) == 3 and report["consistency_rate"] == 1.0


def test_a_physics_blow_up_mid_run_writes_the_summary_and_report_with_the_reason_and_exits_1(monkeypatch, tmp_path, capsys):
    blow_up_after(monkeypatch, 5)
    monkeypatch.chdir(tmp_path)
    status = run.main(["instance=0", "--plan", "reference", "render=false", f"out={tmp_path / 'out'}"])
    out = capsys.readouterr().out
    assert status == 1
    assert "physics failed: step 5 (change-shelf(s1, s2))" in out and "steps: 5" in out
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["stop"] == "physics_failed" and "body can_c1" in report["stopped_because"]
    assert report["steps"] == 5 and not report["success"]
    begins = float(re.search(r"t = ([0-9.]+)-", report["stopped_because"]).group(1))
    assert begins >= sum(r["sim_seconds"] for r in report["records"])


def test_the_reference_plan_in_the_exact_world_is_the_one_the_planner_checked(instance0):
    plan = reference_plan(instance0)
    episode = run_episode(SimulatorWorld(instance0, strict=True), fixed(plan), horizon=200)
    assert episode.stop is Stop.GOAL and len(episode.steps) == len(plan)


def test_an_open_loop_plan_cut_short_by_the_horizon_stops_because_of_the_horizon_as_closed_loop_does(instance0):
    for replan in (None, 2):
        episode = run_episode(SimulatorWorld(instance0), fixed([A.move(0.5, 0)] * 18), horizon=3, replan=replan)
        assert episode.stop is Stop.HORIZON and len(episode.steps) == 3 and "horizon (3 steps)" in episode.reason


def test_a_failed_planner_call_is_recorded_with_its_seconds_statistics_and_error(instance0):
    def plan(state, plans):
        if plans == 1:
            raise PlanningError("out of time", info={"planner": "slow", "expanded": 7})
        return PlanResult("slow", [A.extend()], 0.01, {"expanded": 3})

    episode = run_episode(SimulatorWorld(instance0), plan, horizon=200, replan=1)
    assert episode.stop is Stop.PLANNER_FAILED and len(episode.plans) == 2
    failed = episode.plans[1]
    assert failed.planner == "slow" and failed.from_step == 1 and failed.steps == 0 and failed.error == "out of time"
    assert failed.info == {"planner": "slow", "expanded": 7} and failed.seconds >= 0 and episode.plans[0].error is None


def test_a_run_whose_first_planner_call_fails_reports_that_call_and_no_consistency_rate(monkeypatch, tmp_path, capsys):
    def planner(problem, state, seed, options):
        raise PlanningError("the time limit (0.1 s) ran out", info={"seconds": 0.1, "expanded": 12})

    monkeypatch.setattr(run, "get_planner", lambda name: planner)
    assert run.main(["instance=0", "render=false", f"out={tmp_path}"]) == 1
    assert "mirror agreed at 0/0\n" in capsys.readouterr().out
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["steps"] == 0 and report["consistency_rate"] is None
    [call] = report["plans"]
    assert call["planner"] == "reference" and call["steps"] == 0 and call["info"] == {"seconds": 0.1, "expanded": 12}
    assert call["error"] == "the time limit (0.1 s) ran out"
