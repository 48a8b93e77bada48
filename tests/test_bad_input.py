"""Bad input is rejected with an error that names the file, the field and the reason, and changes nothing."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

from tamp_mj import InstanceError, PreconditionError, Simulator, StateError, load_problem, run
from tamp_mj import actions as A
from tamp_mj.rddl_files import DOMAINS, instance_path
from tamp_mj.validation import MAX_HORIZON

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


# -- instance and domain files that are the wrong kind of file (issue 10 case 6, case 11, issue 7) ---------

BASIC_ARM_INSTANCE = """
non-fluents basic_arm_nf {
    domain = basic_arm;
    objects { block : {b1, b2}; };
    non-fluents { REACH = 2.0; };
}
instance basic_arm_inst {
    domain = basic_arm;
    non-fluents = basic_arm_nf;
    init-state { at(b1) = true; };
    max-nondef-actions = 1;
    horizon = 20;
    discount = 1.0;
}
"""


def test_an_instance_of_another_domain_is_rejected_before_pyrddlgym_reads_it(tmp_path):
    path = write(tmp_path, BASIC_ARM_INSTANCE, "instance.rddl")
    error = rejected(path)
    assert str(error) == f"{path}: domain: not a can_storage instance (its domain is basic_arm)"


def test_an_instance_whose_domain_line_names_another_domain_is_rejected(tmp_path):
    text = INSTANCE0.replace("instance can_storage_inst0 {\n    domain = can_storage;", "instance can_storage_inst0 {\n    domain = other;")
    error = rejected(write(tmp_path, text))
    assert error.field == "domain" and "its domain is other" in error.reason


def test_a_horizon_of_zero_is_rejected(tmp_path):
    error = rejected(write(tmp_path, edited("horizon = 200;", "horizon = 0;")))
    assert error.field == "horizon" and "from 1 to" in error.reason


def test_a_discount_above_one_is_rejected(tmp_path):
    error = rejected(write(tmp_path, edited("discount = 0.99;", "discount = 1.5;")))
    assert error.field == "discount"


def test_a_file_with_two_instance_blocks_is_rejected_rather_than_running_the_last(tmp_path):
    second = INSTANCE0.replace("can_storage_inst0", "can_storage_inst9").replace("can_storage_nf0", "can_storage_nf9")
    error = rejected(write(tmp_path, INSTANCE0 + second))
    assert error.field == "instance" and "can_storage_inst0, can_storage_inst9" in error.reason


def test_a_domain_file_given_as_the_instance_is_rejected(tmp_path):
    error = rejected(DOMAINS["deterministic"])
    assert error.field == "instance" and "is it a domain file?" in error.reason


@pytest.mark.parametrize("text, reason", [
    ("", "the file is empty"),
    ("// only a comment\n", "the file is empty"),
    (INSTANCE0, "is it an instance file?"),
])
def test_a_domain_file_without_a_domain_is_blamed_on_the_domain_file(tmp_path, text, reason):
    domain = write(tmp_path, text, "d.rddl")
    error = rejected(instance_path(1), domain)
    assert error.path == domain and error.field == "domain" and reason in error.reason


def test_a_domain_without_a_reward_is_blamed_on_the_domain_file(tmp_path):
    text = re.sub(r"reward = .*?;\n", "", DOMAINS["deterministic"].read_text(), count=1, flags=re.S)
    domain = write(tmp_path, text, "d.rddl")
    error = rejected(instance_path(1), domain)
    assert error.path == domain and error.field == "structure"


# -- actions of the wrong name, type or value (issue 10 cases 3 and 4) ------------------------------------


@pytest.mark.parametrize("action, name, reason", [
    ({"extend-to-shelf": "false"}, "extend-to-shelf", "must be true or false, got 'false'"),
    ({"extend-to-shelf": 1}, "extend-to-shelf", "must be true or false"),
    ({"move_x": float("nan")}, "move_x", "must be a finite number, got nan"),
    ({"move_y": float("inf")}, "move_y", "must be a finite number, got inf"),
    ({"move_x": True}, "move_x", "must be a real number"),
    ({"move_x": "2"}, "move_x", "must be a real number"),
    ({"pick-up___c9": True}, "pick-up___c9", "its pick-up actions are pick-up___c0, pick-up___c1, pick-up___c2"),
    ({"pickup___c0": True}, "pickup___c0", "did you mean pick-up___c0?"),
    (["extend-to-shelf"], "action", "must map action names to values"),
])
def test_a_malformed_action_is_refused_naming_it_and_changes_nothing(instance0, action, name, reason):
    sim = Simulator(instance0)
    for strict in (False, True):
        with pytest.raises(PreconditionError) as caught:
            sim.step(action, strict=strict)
        assert caught.value.action == name and reason in caught.value.reason
        assert sim.state == instance0.initial and sim.steps == 0
    assert sim.step(A.extend(), strict=True).state.arm_y == 0.0


def test_numpy_values_of_the_right_type_are_accepted(instance0):
    sim = Simulator(instance0)
    assert sim.step({"extend-to-shelf": np.bool_(True)}, strict=True).applied
    assert sim.step({"move_x": np.float32(2.0)}, strict=True).state.arm_x == 2.0


# -- set_state with the same rules as an instance (issue 10 case 7) ---------------------------------------


def _with_can(state, can, **changes):
    return replace(state, cans={**state.cans, can: replace(state.cans[can], **changes)})


@pytest.mark.parametrize("change, fluent", [
    (lambda s: replace(s, held_can="c0"), "on-shelf(c0, s1)"),
    (lambda s: replace(s, working_shelf="s7"), "working-shelf"),
    (lambda s: replace(s, arm_x=50.0), "x_position_a"),
    (lambda s: replace(s, arm_y=float("nan")), "y_position_a"),
    (lambda s: replace(s, arm_y=3.0 - 10.0), "y_position_a"),
    (lambda s: _with_can(s, "c0", x=float("nan")), "x_position_c(c0)"),
    (lambda s: _with_can(s, "c2", x=3.5), "x_position_c(c2)"),  # overlaps c1 at (4, 7) on s2
    (lambda s: _with_can(s, "c0", shelf=None), "on-shelf(c0, ?s)"),
    (lambda s: replace(s, held_can="c9"), "holding"),
])
def test_set_state_refuses_an_impossible_state_and_leaves_the_simulator_as_it_was(instance0, change, fluent):
    sim = Simulator(instance0)
    sim.step(A.extend(), strict=True)
    before = sim.state
    with pytest.raises(StateError, match=re.escape(fluent)):
        sim.set_state(change(instance0.initial))
    assert sim.state == before
    assert sim.step(A.move(2, 0), strict=True).state.arm_x == 2.0


def test_set_state_accepts_a_held_can_and_cans_touching_edge_to_edge(instance0):
    sim = Simulator(instance0)
    state = _with_can(instance0.initial, "c2", x=3.0)  # c2 [3, 4] touches c1 [4, 5]
    sim.set_state(state)
    held = replace(_with_can(state, "c0", shelf=None, x=2.0, y=1.0), held_can="c0", arm_x=2.0, arm_y=1.0)
    sim.set_state(held)
    assert sim.state == held


@pytest.mark.parametrize("horizon", [MAX_HORIZON + 1, 1_000_000_000])
def test_a_horizon_beyond_the_limit_is_refused_before_any_memory_is_allocated_for_it(tmp_path, capsys, horizon):
    path = write(tmp_path, edited("horizon = 200;", f"horizon = {horizon};"))
    assert run.main([f"instance={path}", "render=false", f"out={tmp_path / 'out'}"]) == 2
    assert capsys.readouterr().err.strip() == f"error: {path}: horizon: must be from 1 to {MAX_HORIZON} steps, got {horizon}"
    assert load_problem(write(tmp_path, edited("horizon = 200;", f"horizon = {MAX_HORIZON};"), "longest.rddl")).horizon == MAX_HORIZON


def test_an_instance_naming_a_non_fluents_block_it_does_not_define_is_rejected(tmp_path):
    error = rejected(write(tmp_path, edited("non-fluents = can_storage_nf0;", "non-fluents = missing_nf;")))
    assert error.field == "non-fluents" and "missing_nf" in error.reason and "can_storage_nf0" in error.reason


@pytest.mark.parametrize("option, given, message", [
    ("instance", "", "error: instance: is empty; give 0..3 or the path of an instance file"),
    ("domain", "", "error: domain: is empty; give deterministic, stochastic, concurrent, concurrent-stochastic or the path of a domain file"),
    ("instance", "{tmp}", "error: {tmp}: instance: is a directory; give 0..3 or the path of an instance file"),
    ("domain", "{tmp}", "error: {tmp}: domain: is a directory; give deterministic, stochastic, concurrent, concurrent-stochastic or the path of a domain file"),
    ("instance", "{tmp}/missing.rddl", "error: {tmp}/missing.rddl: instance: no such file"),
    ("domain", "{tmp}/missing.rddl", "error: {tmp}/missing.rddl: domain: no such file"),
    ("domain", "x.rddl", "error: x.rddl: domain: no such file"),
    ("domain", "stochastc", "error: stochastc: domain: unknown domain; use one of deterministic, stochastic, concurrent, concurrent-stochastic or the path of a domain file"),
    ("instance", "7", "error: 7: instance: unknown instance number; the paper's instances are 0, 1, 2, 3"),
])
def test_a_missing_empty_or_unknown_file_option_says_which_it_is(tmp_path, capsys, option, given, message):
    given, message = given.format(tmp=tmp_path), message.format(tmp=tmp_path)
    assert run.main([f"{option}={given}", "render=false", f"out={tmp_path / 'out'}"]) == 2
    assert capsys.readouterr().err.strip() == message


def test_domain_and_instance_files_of_any_name_are_read_alike(tmp_path):
    domain = write(tmp_path, DOMAINS["deterministic"].read_text(), "mydomain.txt")
    instance = write(tmp_path, INSTANCE0, "myinst.txt")
    assert load_problem(instance, domain).domain_path == domain
