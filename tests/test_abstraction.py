"""The abstraction: physics read back as fluents, and fluents turned into poses and joint targets."""

from __future__ import annotations

import math
from dataclasses import replace

import mujoco
import numpy as np
import pytest

from tamp_mj import StateError, load_problem
from tamp_mj.abstraction import fluent_values, read_fluents, read_state
from tamp_mj.arms.gantry import arm_targets
from tamp_mj.arms.gantry_layout import METRES_PER_UNIT, pad_length
from tamp_mj.layout import LIFT, can_position
from tamp_mj.scene import build_scene
from tamp_mj.symbolic_state import CanState


@pytest.mark.parametrize("instance", [0, 1, 2, 3])
def test_the_home_keyframe_reads_back_as_the_instances_initial_state(instance):
    problem = load_problem(instance)
    scene = build_scene(problem)
    data = scene.make_data()
    mujoco.mj_step(scene.model, data, nstep=50)  # contacts form once the cans rest on their boards
    state = read_state(scene, data)
    initial = problem.initial
    assert (state.working_shelf, state.held_can) == (initial.working_shelf, initial.held_can)
    assert state.arm_x == pytest.approx(initial.arm_x, abs=1e-3)
    assert state.arm_y == pytest.approx(initial.arm_y, abs=1e-3)
    for can, place in initial.cans.items():
        assert state.cans[can].shelf == place.shelf
        assert (state.cans[can].x, state.cans[can].y) == pytest.approx((place.x, place.y), abs=1e-2)


def test_physics_and_prediction_name_the_same_fluents(instance0):
    scene = build_scene(instance0)
    assert read_fluents(scene, scene.make_data()).keys() == fluent_values(instance0, instance0.initial).keys()


def settled(problem):
    scene = build_scene(problem)
    data = scene.make_data()
    mujoco.mj_step(scene.model, data, nstep=50)
    return scene, data


def test_a_knocked_over_can_stands_on_no_shelf_and_is_no_symbolic_state(instance0):
    scene, data = settled(instance0)
    address = scene.model.jnt_qposadr[scene.model.joint("can_c0").id]
    tilt = math.radians(30)
    data.qpos[address + 3 : address + 7] = [math.cos(tilt / 2), math.sin(tilt / 2), 0, 0]
    mujoco.mj_forward(scene.model, data)
    assert not read_fluents(scene, data)["on-shelf(c0, s1)"]
    with pytest.raises(StateError, match="c0"):
        read_state(scene, data)


def test_a_can_lifted_above_its_board_is_not_on_it(instance0):
    scene, data = settled(instance0)
    address = scene.model.jnt_qposadr[scene.model.joint("can_c0").id]
    data.qpos[address + 2] += LIFT
    mujoco.mj_forward(scene.model, data)
    assert not read_fluents(scene, data)["on-shelf(c0, s1)"]


def test_the_working_shelf_follows_the_arms_height_and_the_safe_position_its_depth(instance0):
    scene, data = settled(instance0)
    data.qpos[scene.rig.qpos["arm_z"]] = scene.layout.board_tops["s2"]
    data.qpos[scene.rig.qpos["arm_y"]] = 0.0  # the tip on the front edge: on the shelf, as after extend
    mujoco.mj_forward(scene.model, data)
    values = read_fluents(scene, data)
    assert values["working-shelf(s2)"] and not values["working-shelf(s1)"]
    assert not values["safe-position"]
    data.qpos[scene.rig.qpos["arm_z"]] = 0.5 * sum(scene.layout.board_tops.values())
    data.qpos[scene.rig.qpos["arm_y"]] = -0.25
    mujoco.mj_forward(scene.model, data)
    values = read_fluents(scene, data)
    assert not values["working-shelf(s1)"] and not values["working-shelf(s2)"]
    assert values["safe-position"]


def test_the_predicted_safe_position_is_the_domains_even_a_rounding_error_in_front_of_the_shelf(instance0):
    # The domain tests halfway between SAFE_POSITION_Y and MIN_Y; validation accepts a tip at MIN_Y - 1e-9.
    expected = {instance0.safe_y: True, instance0.bounds.y0 - 1e-10: False, instance0.bounds.y0: False}
    for arm_y, safe in expected.items():
        assert fluent_values(instance0, replace(instance0.initial, arm_y=arm_y))["safe-position"] is safe, arm_y


def test_a_held_can_rides_lifted_in_front_of_the_tip_with_the_pads_on_its_middle(instance0):
    layout = build_scene(instance0).layout
    initial = instance0.initial
    cans = dict(initial.cans, c0=CanState(None, 2.0, 2.5))
    state = type(initial)(arm_x=2.0, arm_y=2.0, working_shelf="s1", held_can="c0", cans=cans)
    targets = arm_targets(layout, state)
    free = arm_targets(layout, initial)
    assert targets.z == pytest.approx(layout.board_tops["s1"] + LIFT)
    assert free.reach == 0.0 and free.grip == 0.0
    # The pads' middle (half a pad behind the tip, plus the reach) is the can's middle.
    pads_middle = targets.y - 0.5 * pad_length(layout) + targets.reach
    assert pads_middle == pytest.approx(can_position(layout, "c0", state)[1])
    assert 0 < targets.grip < layout.can_radii["c0"]
    assert targets.x == pytest.approx((2.5 - 5.0) * METRES_PER_UNIT)
    assert np.isclose(can_position(layout, "c0", state)[2], layout.board_tops["s1"] + 0.05 + LIFT)
