"""Physics realises every state the domain allows (edges, corners, touching cans, other shelf, arm and can sizes,
two to six shelves), and what it cannot build is refused with a clear error."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from layouts import write_instance
from realisation import assert_realised
from tamp_mj import InstanceError, load_problem
from tamp_mj import actions as A
from tamp_mj.generator import SPACE, generate_instance
from tamp_mj.arms.limits import MIN_CAN_SIDE
from tamp_mj.planners.reference import reference_plan
from tamp_mj.scene import build_scene

ROOT = Path(__file__).resolve().parent.parent

# Spaced cans on s2: gathering the cans of s1 there is the shortest plan, so
# the reference planner picks up every can of s1.
SPACED_ON_S2 = [(1, 1.0, 2.0, 1.0, 1.0), (1, 4.0, 2.0, 1.0, 1.0), (1, 7.0, 2.0, 1.0, 1.0), (1, 2.5, 5.0, 1.0, 1.0), (1, 5.5, 5.0, 1.0, 1.0)]


def test_cans_in_the_four_corners_are_picked_up_in_physics(tmp_path):
    corners = [(0, 0.0, 0.0, 1.0, 1.0), (0, 9.0, 0.0, 1.0, 1.0), (0, 0.0, 9.0, 1.0, 1.0), (0, 9.0, 9.0, 1.0, 1.0)]
    assert_realised(load_problem(write_instance(tmp_path / "corners.rddl", corners + SPACED_ON_S2)))


def test_cans_touching_edge_to_edge_in_a_row_and_a_column_are_picked_up_in_physics(tmp_path):
    row = [(0, 3.0, 0.0, 1.0, 1.0), (0, 4.0, 0.0, 1.0, 1.0), (0, 5.0, 0.0, 1.2, 1.0), (0, 4.0, 1.0, 1.0, 1.5)]
    assert_realised(load_problem(write_instance(tmp_path / "touching.rddl", row + SPACED_ON_S2)))


def test_a_can_put_down_between_two_others_and_one_put_into_the_front_left_corner_are_realised(tmp_path):
    # s1: c0 and c1 one can-width apart; s2: c2 at the front edge, c3 in the back-left corner (x = 0, y = 9).
    cans = [(0, 3.0, 5.0, 1.0, 1.0), (0, 5.0, 5.0, 1.0, 1.0), (1, 4.0, 0.0, 1.0, 1.0), (1, 0.0, 9.0, 1.0, 1.0)]
    problem = load_problem(write_instance(tmp_path / "between.rddl", cans))
    plan = [
        A.move(4, 0), A.change_shelf("s1", "s2"), A.extend(), A.pick_up("c2"), A.retract(), A.change_shelf("s2", "s1"),
        A.extend(), A.move(0, 5), A.put_down("c2"),  # edge to edge with c0 and c1, the arm between them
        A.retract(), A.change_shelf("s1", "s2"), A.move(-4, 0), A.extend(), A.move(0, 9), A.pick_up("c3"),
        A.retract(), A.change_shelf("s2", "s1"), A.extend(), A.put_down("c3"),  # at (0, 0): the front edge and corner
    ]
    executor = assert_realised(problem, plan)
    state = executor.read_state()
    assert (state.cans["c2"].x, state.cans["c2"].y) == pytest.approx((4.0, 5.0), abs=0.1)
    assert (state.cans["c3"].x, state.cans["c3"].y) == pytest.approx((0.0, 0.0), abs=0.1)


def test_a_wide_can_epsilon_ahead_with_the_arms_centre_line_on_its_edge_is_grasped_and_centred(tmp_path):
    cans = [(0, 4.0, 3.0, 2.0, 1.0), (1, 4.0, 7.0, 1.0, 1.0)]
    problem = load_problem(write_instance(tmp_path / "offset.rddl", cans, arm=0.5))
    # The arm's centre line at x = 4, the can's left edge; its tip EPSILON = 1 in front of the can.
    plan = [A.move(3.75, 0), A.extend(), A.move(0, 2), A.pick_up("c0")]
    executor = assert_realised(problem, plan + [A.retract(), A.change_shelf("s1", "s2"), A.extend(), A.put_down("c0")])
    assert executor.records[3].physical["x_position_c(c0)"] == pytest.approx(3.0, abs=0.1)  # centred on the arm


@pytest.mark.parametrize("size, cans", [
    ((3.0, 3.0), [(0, 0.0, 0.0, 1.0, 1.0), (0, 2.0, 2.0, 1.0, 1.0), (1, 2.0, 0.0, 1.0, 1.0)]),
    ((20.0, 5.0), [(0, 0.0, 0.0, 1.0, 1.0), (0, 19.0, 4.0, 1.0, 1.0), (1, 10.0, 2.0, 1.5, 1.0)]),
    ((5.0, 20.0), [(0, 4.0, 0.0, 1.0, 1.0), (0, 0.0, 19.0, 1.0, 1.0), (1, 2.0, 10.0, 1.0, 1.5)]),
], ids=["3x3 arm 0.5", "20x5", "5x20"])
def test_shelves_of_other_sizes_and_shapes_are_realised(tmp_path, size, cans):
    arm = 0.5 if size == (3.0, 3.0) else 1.0
    assert_realised(load_problem(write_instance(tmp_path / "shelf.rddl", cans, size=size, arm=arm)))


@pytest.mark.parametrize("arm", [0.5, 1.0, 2.0])
def test_arms_narrower_and_wider_than_the_cans_are_realised(tmp_path, arm):
    # c0 in the front-left corner: a 2-wide arm reaches it with its centre line on the can's right edge.
    cans = [(0, 0.0, 0.0, 1.0, 1.0), (0, 7.0, 4.0, 2.0, 0.8), (1, 4.0, 4.4, 0.6, 1.2)]
    assert_realised(load_problem(write_instance(tmp_path / "arm.rddl", cans, arm=arm)))


def test_cans_whose_sides_differ_are_realised(tmp_path):
    cans = [(0, 0.0, 0.0, 0.5, 3.0), (0, 5.0, 6.0, 3.0, 0.5), (1, 2.0, 2.0, 2.5, 1.0), (1, 7.0, 0.0, 0.8, 1.7)]
    assert_realised(load_problem(write_instance(tmp_path / "sides.rddl", cans)))


@pytest.mark.parametrize("shelves", [2, 3, 4, 5, 6])
def test_two_to_six_shelves_are_realised(tmp_path, shelves):
    cans = [(0, 2.0, 2.0, 1.0, 1.0), (shelves - 1, 9.0, 9.0, 1.0, 1.0), (shelves // 2, 0.0, 5.0, 1.0, 1.0)]
    assert_realised(load_problem(write_instance(tmp_path / "stack.rddl", cans, shelves=shelves)))


def test_the_smallest_can_the_mirror_builds_is_realised(tmp_path):
    side = round(MIN_CAN_SIDE, 2)  # exactly at the limit
    cans = [(0, 0.0, 0.0, side, side), (1, 4.0, 7.0, 1.0, side)]
    assert_realised(load_problem(write_instance(tmp_path / "small.rddl", cans, arm=side)))


def test_a_can_too_small_for_the_pads_loads_but_the_scene_refuses_it_naming_the_fluent(tmp_path):
    path = write_instance(tmp_path / "tiny.rddl", [(0, 2.0, 2.0, 0.01, 1.0), (1, 4.0, 7.0, 1.0, 1.0)])
    problem = load_problem(path)  # the domain allows it: symbolic users are not restricted
    with pytest.raises(InstanceError) as refused:
        build_scene(problem)
    assert refused.value.field == "SIZE_X_c(c0)" and refused.value.path == path
    assert f"at least {MIN_CAN_SIDE:.2f} units" in refused.value.reason


def test_the_command_line_refuses_a_can_too_small_before_planning_in_one_line(tmp_path):
    path = write_instance(tmp_path / "tiny.rddl", [(0, 2.0, 2.0, 1.0, 0.2), (1, 4.0, 7.0, 1.0, 1.0)])
    done = subprocess.run(
        [sys.executable, "-m", "tamp_mj.run", f"instance={path}", "arm=gantry", "render=false", f"out={tmp_path / 'out'}"],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert lines[0].startswith("error: ") and str(path) in lines[0] and "SIZE_Y_c(c0): " in lines[0]
    assert "too small for the physical mirror" in lines[0]
    assert not (tmp_path / "out" / "report.json").exists()


SEEDS_PER_REGION = 5


@pytest.mark.parametrize("region, seed", [(region, seed) for region in SPACE for seed in range(SEEDS_PER_REGION)])
def test_the_reference_plan_of_an_instance_drawn_from_the_legal_space_is_realised_in_physics(region, seed, tmp_path):
    problem = load_problem(generate_instance(seed, tmp_path / "drawn.rddl", SPACE[region]))
    assert_realised(problem, reference_plan(problem))
