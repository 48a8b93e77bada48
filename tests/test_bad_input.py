"""Bad input is rejected with an error that names the file, the field and the reason, and changes nothing."""

from __future__ import annotations

import pytest

from tamp_mj import InstanceError, PreconditionError, Simulator, load_problem
from tamp_mj import actions as A
from tamp_mj.rddl_files import DOMAINS, instance_path

INSTANCE0 = instance_path(0).read_text()


def write(tmp_path, text, name="bad.rddl"):
    path = tmp_path / name
    path.write_text(text)
    return path


def edited(old: str, new: str) -> str:
    assert old in INSTANCE0
    return INSTANCE0.replace(old, new)


def rejected(path, domain="deterministic") -> InstanceError:
    with pytest.raises(InstanceError) as caught:
        load_problem(path, domain)
    return caught.value


def test_a_syntax_error_in_an_instance_names_the_instance_file(tmp_path):
    path = write(tmp_path, edited("x_position_c(c0) = 2.0;", "x_position_c(c0) = = 2.0;"))
    error = rejected(path)
    assert error.path == path and error.field == "syntax" and "2.0" in error.reason


def test_a_syntax_error_in_a_domain_names_the_domain_file(tmp_path):
    domain = write(tmp_path, DOMAINS["deterministic"].read_text().replace("safe-position = (", "safe-position = (("), "d.rddl")
    error = rejected(instance_path(0), domain)
    assert error.path == domain and error.field == "syntax"


def test_overlapping_cans_on_one_shelf_are_rejected(tmp_path):
    error = rejected(write(tmp_path, edited("x_position_c(c1) = 4.0; y_position_c(c1) = 7.0;",
                                            "x_position_c(c1) = 1.5; y_position_c(c1) = 7.5;")))
    assert error.field == "x_position_c(c2)" and "overlaps c1 on shelf s2" in error.reason


def test_cans_on_different_shelves_may_share_coordinates(tmp_path):
    problem = load_problem(write(tmp_path, edited("x_position_c(c1) = 4.0; y_position_c(c1) = 7.0;",
                                                  "x_position_c(c1) = 2.0; y_position_c(c1) = 2.0;")))
    assert problem.initial.cans["c1"].x == problem.initial.cans["c0"].x


def test_a_can_outside_its_shelf_is_rejected(tmp_path):
    error = rejected(write(tmp_path, edited("x_position_c(c0) = 2.0;", "x_position_c(c0) = 9.5;")))
    assert error.field == "x_position_c(c0)" and "outside shelf s1" in error.reason


def test_a_can_on_two_shelves_is_rejected(tmp_path):
    error = rejected(write(tmp_path, edited("on-shelf(c0, s1) = true;", "on-shelf(c0, s1) = true; on-shelf(c0, s2) = true;")))
    assert error.field == "on-shelf(c0, ?s)" and "2 shelves" in error.reason


def test_a_can_on_no_shelf_is_rejected(tmp_path):
    error = rejected(write(tmp_path, edited("on-shelf(c0, s1) = true;", "")))
    assert error.field == "on-shelf(c0, ?s)" and "no shelf" in error.reason


def test_an_unknown_object_is_rejected(tmp_path):
    error = rejected(write(tmp_path, edited("on-shelf(c0, s1) = true;", "on-shelf(c9, s1) = true;")))
    assert error.path.name == "bad.rddl" and "c9" in str(error)


def test_no_working_shelf_is_rejected(tmp_path):
    error = rejected(write(tmp_path, edited("working-shelf(s1) = true;", "")))
    assert error.field == "working-shelf"


def test_an_arm_outside_the_shelves_is_rejected(tmp_path):
    error = rejected(write(tmp_path, edited("x_position_a = 0.0;", "x_position_a = 30.0;")))
    assert error.field == "x_position_a"


def test_an_unknown_instance_number_is_rejected():
    with pytest.raises(InstanceError, match="unknown instance number"):
        load_problem(7)


def test_a_missing_instance_file_is_rejected(tmp_path):
    with pytest.raises(InstanceError, match="no such file"):
        load_problem(tmp_path / "nothing.rddl")


def test_an_unknown_domain_is_rejected():
    with pytest.raises(InstanceError, match="unknown domain"):
        load_problem(0, "quantum")


def test_an_action_that_violates_its_preconditions_names_the_step_and_fluent(instance0):
    sim = Simulator(instance0)
    sim.step(A.extend(), strict=True)
    before = sim.state
    with pytest.raises(PreconditionError) as caught:
        sim.step(A.pick_up("c0"), strict=True)
    assert caught.value.step == 1 and "pick-up-conditions(c0) is false" in str(caught.value)
    assert sim.state == before and sim.steps == 1


def test_a_blocked_move_is_a_precondition_error_in_strict_mode(instance0):
    sim = Simulator(instance0)
    sim.step(A.extend(), strict=True)
    with pytest.raises(PreconditionError, match="break_x"):
        sim.step(A.move(dx=20.0), strict=True)


def test_an_action_the_domain_does_not_have_is_rejected(instance0):
    sim = Simulator(instance0)
    with pytest.raises(PreconditionError, match="fly"):
        sim.step({"fly": True})
    assert sim.state == instance0.initial
