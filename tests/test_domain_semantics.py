"""The can_storage rules, one test per rule, on the exact pyRDDLGym simulator."""

from __future__ import annotations

from dataclasses import replace

import pytest

from tamp_mj import Simulator, load_problem
from tamp_mj import actions as A
from tamp_mj.symbolic_state import CanState

# Instance 0: c0 on s1 at (2, 2); c1 at (4, 7) and c2 at (1, 7) on s2; the arm
# at x = 0 in the safe position in front of s1.


@pytest.fixture
def sim(instance0):
    return Simulator(instance0)


def at(sim, **changes):
    """Puts the simulator in the initial state with some fields replaced."""
    state = replace(sim.problem.initial, **changes)
    sim.set_state(state)
    return state


def holding_c0(sim, arm_x=2.0, arm_y=1.0):
    """The arm on s1 holding c0 right in front of its tip."""
    cans = dict(sim.problem.initial.cans)
    cans["c0"] = CanState(None, arm_x, arm_y)
    return at(sim, arm_x=arm_x, arm_y=arm_y, held_can="c0", cans=cans)


def test_the_arm_changes_shelf_from_the_safe_position(sim):
    assert sim.step(A.change_shelf("s1", "s2")).state.working_shelf == "s2"


def test_the_arm_cannot_change_shelf_while_on_a_shelf(sim):
    at(sim, arm_y=0.0)
    assert sim.step(A.change_shelf("s1", "s2")).state.working_shelf == "s1"


def test_change_shelf_must_start_from_the_working_shelf(sim):
    assert sim.step(A.change_shelf("s2", "s1")).state.working_shelf == "s1"


def test_extend_enters_the_working_shelf_at_its_front_edge(sim):
    state = sim.step(A.extend()).state
    assert (state.arm_x, state.arm_y) == (0.0, sim.problem.bounds.y0)


def test_retract_returns_to_the_safe_position(sim):
    at(sim, arm_x=5.0, arm_y=6.0)
    assert sim.step(A.retract()).state.arm_y == sim.problem.safe_y


def test_a_move_that_would_leave_the_shelf_is_ignored(sim):
    at(sim, arm_x=8.0, arm_y=0.0)
    assert sim.step(A.move(dx=1.5)).state.arm_x == 8.0
    assert sim.step(A.move(dx=1.0)).state.arm_x == 9.0
    assert sim.step(A.move(dy=10.5)).state.arm_y == 0.0
    assert sim.step(A.move(dy=-0.5)).state.arm_y == 0.0


def test_moves_in_depth_need_the_arm_on_a_shelf(sim):
    assert sim.step(A.move(dy=1.0)).state.arm_y == sim.problem.safe_y


def test_a_horizontal_move_through_a_can_is_ignored(sim):
    at(sim, arm_x=0.0, arm_y=2.5)  # the tip is level with c0 at x in [2, 3]
    assert sim.step(A.move(dx=4.0)).state.arm_x == 0.0
    assert sim.step(A.move(dx=1.0)).state.arm_x == 1.0  # up to touching is fine


def test_a_move_in_depth_through_a_can_is_ignored(sim):
    at(sim, arm_x=2.5, arm_y=0.0)
    assert sim.step(A.move(dy=5.0)).state.arm_y == 0.0
    assert sim.step(A.move(dy=2.0)).state.arm_y == 2.0


def test_a_held_can_moves_with_the_arm(sim):
    holding_c0(sim)
    state = sim.step(A.move(dx=3.0, dy=1.5)).state
    assert (state.arm_x, state.arm_y) == (5.0, 2.5)
    assert (state.cans["c0"].x, state.cans["c0"].y) == (5.0, 2.5)


def test_a_held_can_is_not_dragged_through_another_can(sim):
    cans = dict(sim.problem.initial.cans)
    cans["c0"] = CanState(None, 2.0, 1.0)
    cans["c1"] = CanState("s1", 6.0, 1.2)  # to the right, level with the held can
    at(sim, arm_x=2.0, arm_y=0.5, held_can="c0", cans=cans)
    # The arm itself (y in [0, 0.5]) would pass under c1; the held can (y in [1, 2]) would not.
    assert sim.step(A.move(dx=5.0)).state.arm_x == 2.0
    assert sim.step(A.move(dx=3.0)).state.arm_x == 5.0


def test_a_held_can_is_not_retracted_through_a_can_in_front_of_it(sim):
    cans = dict(sim.problem.initial.cans)
    cans["c0"] = CanState(None, 2.0, 5.0)
    cans["c1"] = CanState("s1", 2.8, 2.0)  # overlaps the held can's x range, not the arm's [2, 2.5]
    at(sim, arm_x=1.5, arm_y=5.0, held_can="c0", cans=cans)
    assert sim.step(A.retract()).state.arm_y == 5.0


def test_put_down_leaves_the_can_on_the_working_shelf_where_it_is(sim):
    holding_c0(sim, arm_x=6.0, arm_y=3.0)
    state = sim.step(A.put_down("c0")).state
    assert state.held_can is None
    assert state.cans["c0"] == CanState("s1", 6.0, 3.0)


def test_put_down_needs_the_arm_on_a_shelf(sim):
    holding_c0(sim, arm_y=sim.problem.safe_y)
    assert sim.step(A.put_down("c0")).state.held_can == "c0"


def test_pick_up_takes_a_can_within_reach_straight_ahead(sim):
    at(sim, arm_x=2.3, arm_y=1.0)
    state = sim.step(A.pick_up("c0")).state
    assert state.held_can == "c0" and state.cans["c0"].shelf is None
    assert state.cans["c0"].x == pytest.approx(2.3)  # centred on the arm by the closing gripper


@pytest.mark.parametrize(
    "arm_x, arm_y, why",
    [(2.0, 0.5, "beyond EPSILON"), (3.6, 1.5, "not straight ahead"), (0.5, 1.0, "beside the can")],
)
def test_pick_up_needs_the_can_close_and_straight_ahead(sim, arm_x, arm_y, why):
    at(sim, arm_x=arm_x, arm_y=arm_y)
    assert sim.step(A.pick_up("c0")).state.held_can is None, why


def test_pick_up_needs_nothing_between_the_arm_and_the_can(sim):
    cans = dict(sim.problem.initial.cans)
    cans["c0"] = CanState("s1", 2.0, 2.0)
    cans["c1"] = CanState("s1", 2.6, 1.0)  # x in [2.6, 3.6] overlaps the arm's [2, 3]
    at(sim, arm_x=2.0, arm_y=1.0, cans=cans)
    # c1 stands between the tip (y = 1) and c0 (y = 2).
    assert sim.step(A.pick_up("c0")).state.held_can is None


def test_pick_up_takes_only_cans_of_the_working_shelf(sim):
    at(sim, arm_x=4.0, arm_y=6.5)  # c1 is at (4, 7) but on s2
    assert sim.step(A.pick_up("c1")).state.held_can is None


def test_two_change_shelf_actions_at_once_leave_exactly_one_working_shelf(sim):
    state = sim.step({**A.change_shelf("s1", "s2"), **A.change_shelf("s2", "s1")}).state
    assert state.working_shelf == "s1"


def test_several_boolean_actions_at_once_are_a_noop(sim):
    at(sim, arm_x=2.0, arm_y=1.0)
    before = sim.state
    transition = sim.step({**A.pick_up("c0"), **A.retract(), "move_x": 1.0})
    assert transition.state == before and not transition.applied


def test_real_moves_are_ignored_in_a_step_with_a_boolean_action(sim):
    state = sim.step({**A.extend(), "move_x": 3.0}).state
    assert (state.arm_x, state.arm_y) == (0.0, 0.0)


def test_move_x_is_applied_before_move_y(sim):
    at(sim, arm_x=2.0, arm_y=0.0)
    # Straight ahead is c0; first sideways to x = 4, then ahead, is free.
    state = sim.step(A.move(dx=2.0, dy=3.0)).state
    assert (state.arm_x, state.arm_y) == (4.0, 3.0)


def test_reward_is_one_at_the_goal_step_and_the_episode_ends(sim):
    holding_c0(sim, arm_x=7.0, arm_y=0.0)
    sim.step(A.change_shelf("s1", "s2"))  # ignored: not in the safe position
    sim.step(A.retract())
    sim.step(A.change_shelf("s1", "s2"))
    assert sim.step(A.extend()).reward == 0.0
    last = sim.step(A.put_down("c0"))
    assert last.reward == 1.0 and last.goal_reached


def test_the_2023_concurrency_bug_cannot_recur_on_instance_3():
    # The first public formalization lost its working shelf on two simultaneous
    # change-shelf actions, after which the arm drifted to x = 30.
    problem = load_problem(3)
    sim = Simulator(problem)
    state = sim.step({**A.change_shelf("s1", "s2"), **A.change_shelf("s1", "s3")}).state
    assert state.working_shelf == "s1"
    for _ in range(10):
        state = sim.step(A.move(dx=3.0)).state
    assert state.arm_x + problem.arm_width <= problem.bounds.x1
