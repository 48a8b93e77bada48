"""The `jaxplan` planner's plans of the paper's four instances, executed by the Jaco: each reaches the goal with
every step consistent. The planner does not know the Jaco's fingers, so the run asks it again with the next
seed while the Jaco's limits refuse its plan (tamp_mj.realisable.plan_for_arm), as `python -m tamp_mj.run` does."""

from __future__ import annotations

import pytest

from tamp_mj import load_problem
from tamp_mj import actions as A
from tamp_mj.planners import PlanResult, get_planner
from tamp_mj.realisable import PLAN_ATTEMPTS, plan_for_arm

from layouts import write_instance
from realisation import assert_mirrored


@pytest.mark.parametrize("instance", [0, 1, 2, 3])
def test_the_jaxplan_plan_of_a_paper_instance_reaches_the_goal_with_the_jaco_agreeing_at_every_step(instance):
    problem = load_problem(instance, arm="jaco")
    result = plan_for_arm(get_planner("jaxplan"), problem, "jaco", None, 0, {"progress": False})
    assert result.info["arm_limits"]["realisable"], result.info["arm_limits"]["refused"]
    assert_mirrored(problem, result.actions)


PICK_C0 = [A.move(2, 0), A.extend(), A.move(0, 2), A.pick_up("c0")]
PICK_C1 = [A.move(4, 0), A.extend(), A.move(0, 2), A.pick_up("c1")]


def close_cans(tmp_path):
    """c1 0.2 units (1 cm) beside c0: the Jaco's fingers cannot grasp c0, but can grasp c1 from its far side."""
    return load_problem(write_instance(tmp_path / "close.rddl", [(0, 2.0, 2.0, 1.0, 1.0), (0, 3.2, 2.0, 1.0, 1.0), (1, 6.0, 6.0, 1.0, 1.0)]))


def test_a_plan_the_arm_cannot_realise_is_planned_again_with_the_next_seed(tmp_path):
    seeds = []

    def planner(problem, state, seed, options):
        seeds.append(seed)
        return PlanResult("fake", PICK_C0 if seed == 7 else PICK_C1, 0.0)

    result = plan_for_arm(planner, close_cans(tmp_path), "jaco", None, 7, {})
    assert seeds == [7, 8] and result.actions == PICK_C1
    info = result.info["arm_limits"]
    assert info["realisable"] and info["planner_seed"] == 8 and len(info["refused"]) == 1
    assert info["refused"][0].startswith("step 3: pick-up(c0): holding(c0): the Jaco's fingers around c0")


def test_a_planner_that_returns_the_same_refused_plan_again_is_not_asked_a_third_time(tmp_path):
    seeds = []

    def planner(problem, state, seed, options):
        seeds.append(seed)
        return PlanResult("fake", list(PICK_C0), 0.0)

    result = plan_for_arm(planner, close_cans(tmp_path), "jaco", None, 0, {})
    assert PLAN_ATTEMPTS > 2 and seeds == [0, 1] and not result.info["arm_limits"]["realisable"]
    assert plan_for_arm(planner, close_cans(tmp_path), "gantry", None, 0, {}).info["arm_limits"]["realisable"]


def test_a_plan_with_a_step_the_domain_rejects_is_left_to_the_executor_not_refused_as_an_arm_limit(tmp_path):
    seeds = []

    def planner(problem, state, seed, options):
        seeds.append(seed)
        return PlanResult("fake", [A.move(2, 0), {"no-such-action": True}, *PICK_C0], 0.0)

    result = plan_for_arm(planner, close_cans(tmp_path), "jaco", None, 0, {})
    assert seeds == [0] and result.info["arm_limits"]["refused"] == []


def test_a_planner_asked_no_times_is_a_usage_error():
    with pytest.raises(ValueError, match="attempts: 0"):
        plan_for_arm(get_planner("reference"), load_problem(0), "jaco", None, 0, {}, attempts=0)
