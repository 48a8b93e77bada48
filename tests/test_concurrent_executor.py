"""Concurrent plans in physics: each step's parts are enacted in pipeline order and checked after each part."""

from __future__ import annotations

import json

import mujoco
import pytest

from tamp_mj import actions as A
from tamp_mj import load_problem
from tamp_mj.arms.gantry_layout import METRES_PER_UNIT
from tamp_mj.executor import Executor
from tamp_mj.run import main

# Instance 2 in two concurrent steps: fetch c0 from s1, bring it to s2 and put it down.
TWO_STEPS = [
    {**A.move(dx=2.0), **A.extend(), **A.move(dy=1.5), **A.pick_up("c0")},
    {**A.retract(), **A.change_shelf("s1", "s2"), **A.extend(), **A.move(dy=2.0), **A.put_down("c0")},
]


@pytest.fixture(scope="module")
def executed():
    executor = Executor(load_problem(2, "concurrent"))
    return executor.run(TWO_STEPS)


def test_a_two_step_concurrent_plan_reaches_the_goal_in_physics_with_every_part_consistent(executed):
    assert [r.consistent for r in executed] == [True, True], [str(m) for r in executed for m in r.mismatches]
    assert executed[-1].goal_reached


def test_each_part_of_a_concurrent_step_is_enacted_in_pipeline_order(executed):
    assert executed[0].outcome == (
        "move(2, 0): applied; extend-to-shelf: applied; move(0, 1.5): applied; pick-up(c0): applied"
    )
    assert executed[1].outcome.split("; ")[:3] == [
        "retract-off-shelf: applied", "change-shelf(s1, s2): applied", "extend-to-shelf: applied"
    ]


def test_a_part_that_does_not_apply_leaves_physics_where_it_was():
    executor = Executor(load_problem(3, "concurrent"))
    # Two change-shelf actions that cancel out, and a put-down without a held can.
    record = executor.step({**A.put_down("c0"), **A.change_shelf("s1", "s2"), **A.change_shelf("s1", "s3")})
    assert record.consistent and "put-down(c0): not applied" in record.outcome
    assert executor.read_state().working_shelf == "s1"


def test_vanilla_jaxplan_on_the_concurrent_domain_reaches_the_goal_in_physics(tmp_path):
    # The paper's settings with a short budget: on this domain JaxPlan solves instance 2 within a few iterations.
    # Its 166-step plan puts c0 down and picks it up again in 160 steps, many after a carry: with the Jaco (the
    # command line's default) aiming by the predicted state alone, its fingers' pushes added up and the mirror
    # disagreed from the 137th step on (docs/physics.md).
    code = main(["instance=2", "--plan", "jaxplan-paper", "domain=concurrent", "epochs=20", "batch=32",
                 "render=false", "progress=false", f"out={tmp_path}"])
    report = json.loads((tmp_path / "report.json").read_text())
    assert code == 0 and report["goal_reached_in_physics"] and report["arm"] == "jaco"
    assert report["consistent_steps"] == report["steps"] > 0


def test_a_fluent_that_disagrees_after_several_parts_is_recorded_once_when_first_seen():
    executor = Executor(load_problem(2, "concurrent"))
    # c1 sits on s2, which the first step never touches: it disagrees after every part and after the step.
    address = executor.model.jnt_qposadr[executor.model.joint("can_c1").id]
    executor.data.qpos[address] += 2 * METRES_PER_UNIT
    mujoco.mj_forward(executor.model, executor.data)
    record = executor.step(TWO_STEPS[0])
    assert [(m.fluent, m.when) for m in record.mismatches] == [("x_position_c(c1)", "after move(2, 0)")]
