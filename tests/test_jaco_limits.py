"""Each class of legal instances and steps the Jaco cannot realise is refused by its limits (tamp_mj.arms.limits),
with one line naming the file or the step, the fluent and the cans; the gantry realises them all."""

from __future__ import annotations

import pytest

from tamp_mj import InstanceError, load_problem
from tamp_mj import actions as A
from tamp_mj.errors import PreconditionError
from tamp_mj.executor import Executor
from tamp_mj.arms.limits import FINGER_REACH, JACO_MAX_CAN_RADIUS, finger_boxes
from tamp_mj.realisable import check_plan

from finger_reach import finger_reach
from layouts import write_instance

PICK_C0 = [A.move(2, 0), A.extend(), A.move(0, 2), A.pick_up("c0")]
"""The arm's centre line on c0 at (2, 2), its tip EPSILON in front of it, and the grasp."""


def test_the_finger_table_holds_the_fingers_collision_meshes_between_its_rows():
    radii = [0.5 * (a[0] + b[0]) for a, b in zip(FINGER_REACH, FINGER_REACH[1:])] + [0.011, JACO_MAX_CAN_RADIUS]
    for radius, grips in finger_reach(radii).items():
        for table, measured in zip(finger_boxes(radius), (grips["around"], grips["closed"])):
            for (x0, x1, y0, y1), (u0, u1, v0, v1) in zip(table, measured):
                assert x0 <= u0 and u1 <= x1 and y0 <= v0 and v1 <= y1, (radius, (x0, x1, y0, y1), (u0, u1, v0, v1))


def test_a_can_too_wide_for_the_jacos_hand_is_refused_naming_the_file_and_the_fluent(tmp_path):
    path = write_instance(tmp_path / "wide.rddl", [(0, 2.0, 2.0, 3.2, 3.0), (1, 6.0, 6.0, 1.0, 1.0)])
    with pytest.raises(InstanceError, match=r"SIZE_Y_c\(c0\): 3 units is too wide for the Jaco's hand: .* at most 2.92 units") as refused:
        load_problem(path, arm="jaco")
    assert refused.value.path == path
    load_problem(path, arm="gantry")


def test_a_grasp_beside_a_can_within_the_fingers_reach_is_refused_by_the_limits_as_by_the_mirror(tmp_path):
    # c1 0.2 units (1 cm) beside c0 along x: the thumb, 2.5 cm past c0's side, comes down on it.
    path = write_instance(tmp_path / "close.rddl", [(0, 2.0, 2.0, 1.0, 1.0), (0, 3.2, 2.0, 1.0, 1.0), (1, 6.0, 6.0, 1.0, 1.0)])
    problem = load_problem(path, arm="jaco")  # the initial layout is no limit: c0 need not be grasped
    with pytest.raises(PreconditionError, match=r"^step 3: pick-up\(c0\): holding\(c0\): the Jaco's fingers around c0 would come .* near c1") as refused:
        check_plan(problem, PICK_C0, "jaco")
    assert refused.value.step == 3
    check_plan(problem, PICK_C0, "gantry")
    record = Executor(problem, arm="jaco").run(PICK_C0)[-1]
    assert record.outcome == "collision with can c1"


def test_a_put_down_beside_a_can_within_the_fingers_reach_is_refused_by_the_limits(tmp_path):
    # c0 carried to s2 and put down 0.33 units (1.65 cm) beside c1: far enough for the fingers closed on it,
    # too near for them opened around it to let it go.
    path = write_instance(tmp_path / "beside.rddl", [(0, 2.0, 2.0, 1.0, 1.0), (1, 3.33, 0.0, 1.0, 1.0)])
    problem = load_problem(path, arm="jaco")
    plan = PICK_C0 + [A.retract(), A.change_shelf("s1", "s2"), A.extend(), A.put_down("c0")]
    with pytest.raises(PreconditionError, match=r"^step 7: put-down\(c0\): on-shelf\(c0, s2\): .* near c1"):
        check_plan(problem, plan, "jaco")
    check_plan(problem, plan, "gantry")
    records = Executor(problem, arm="jaco").run(plan)
    assert all(r.consistent for r in records[:-1]) and records[-1].outcome == "collision with can c1"


def test_a_held_can_carried_past_a_can_within_the_fingers_reach_is_refused_by_the_limits(tmp_path):
    # The domain's sweep of c0 passes 0.2 units beside c1; the fingers around c0 stand 0.5 units out.
    path = write_instance(tmp_path / "past.rddl", [(0, 2.0, 2.0, 1.0, 1.0), (0, 3.2, 4.5, 1.0, 1.0), (1, 6.0, 6.0, 1.0, 1.0)])
    problem = load_problem(path, arm="jaco")
    check_plan(problem, PICK_C0, "jaco")
    with pytest.raises(PreconditionError, match=r"^step 4: move\(0, 4\): y_position_a: .* near c1"):
        check_plan(problem, PICK_C0 + [A.move(0, 4)], "jaco")
    check_plan(problem, PICK_C0 + [A.move(0, 4)], "gantry")

