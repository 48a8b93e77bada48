"""The scene builder: one board per shelf, cans at their instance places, grasp welds, and a stable start."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from tamp_mj import actions as A
from tamp_mj import load_problem
from tamp_mj.abstraction import is_upright, read_fluents
from tamp_mj.arms.gantry import MODEL as GANTRY_MODEL
from tamp_mj.arms.gantry import open_grip
from tamp_mj.arms.gantry_layout import HEADROOM, METRES_PER_UNIT
from tamp_mj.executor import Executor
from tamp_mj.generator import GeneratorSpec, generate_instance
from tamp_mj.layout import CAN_HEIGHT
from tamp_mj.scene import BASE_MODEL, build_scene


def generated(seed: int, tmp_path) -> object:
    spec = GeneratorSpec(n_shelves=2 + seed % 3, n_cans=2 + seed % 4)
    return load_problem(generate_instance(seed, tmp_path / f"generated_{seed}.rddl", spec))


def assert_stable_for_a_second(problem) -> None:
    scene = build_scene(problem)
    data = scene.make_data()
    start = {can: data.xpos[body].copy() for can, body in scene.can_bodies.items()}
    mujoco.mj_step(scene.model, data, nstep=int(round(1.0 / scene.model.opt.timestep)))
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    values = read_fluents(scene, data)
    for can, body in scene.can_bodies.items():
        assert np.linalg.norm(data.xpos[body] - start[can]) < 0.001, can
        assert is_upright(data, body), can
        assert values[f"on-shelf({can}, {problem.initial.cans[can].shelf})"], can


def test_the_rack_loads_alone_with_two_cameras_and_the_contact_options():
    model = mujoco.MjModel.from_xml_path(str(BASE_MODEL))
    assert {model.camera(i).name for i in range(model.ncam)} == {"front_three_quarter", "into_shelves"}
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert model.opt.impratio >= 10


def test_the_gantry_model_loads_alone_with_a_home_keyframe_and_named_sites():
    model = mujoco.MjModel.from_xml_path(str(GANTRY_MODEL))
    assert model.key("home").id == 0
    assert {model.site(i).name for i in range(model.nsite)} == {"tip", "tool"}


@pytest.mark.parametrize("instance", [0, 1, 2, 3])
def test_every_paper_scene_stands_still_for_a_second_with_the_arm_at_home(instance):
    assert_stable_for_a_second(load_problem(instance))


@pytest.mark.parametrize("seed", range(6))
def test_every_generated_scene_stands_still_for_a_second_with_the_arm_at_home(seed, tmp_path):
    assert_stable_for_a_second(generated(seed, tmp_path))


def test_the_scene_stacks_one_board_per_shelf_and_stands_each_can_at_its_scaled_place():
    problem = load_problem(3)
    scene = build_scene(problem)
    data = scene.make_data()
    tops = [scene.layout.board_tops[s] for s in problem.shelves]
    assert tops == sorted(tops) and len(set(tops)) == len(problem.shelves)
    for can, place in problem.initial.cans.items():
        size_x, size_y = problem.can_sizes[can]
        centre = data.xpos[scene.can_bodies[can]]
        assert centre[0] == pytest.approx((place.x + size_x / 2 - 5.0) * METRES_PER_UNIT)
        assert centre[1] == pytest.approx((place.y + size_y / 2) * METRES_PER_UNIT)
        assert centre[2] == pytest.approx(scene.layout.board_tops[place.shelf] + CAN_HEIGHT / 2)


def test_cans_are_cylinders_inside_their_footprints_and_the_boom_inside_the_arms_width(tmp_path):
    problem = generated(3, tmp_path)
    scene = build_scene(problem)
    for can, geom in scene.can_geoms.items():
        assert scene.model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_CYLINDER
        assert 2 * scene.model.geom_size[geom][0] < min(problem.can_sizes[can]) * METRES_PER_UNIT
    boom = scene.model.geom("gantry/boom_collision").id
    assert 2 * scene.model.geom_size[boom][0] < problem.arm_width * METRES_PER_UNIT


def test_a_grasp_weld_is_off_until_both_pads_touch_and_off_again_once_put_down(instance0):
    executor = Executor(instance0)
    weld = executor.scene.welds["c0"]
    executor._engage("c0")  # the pads are nowhere near the can
    assert not executor.data.eq_active[weld]
    for action in (A.move(2, 0), A.extend(), A.move(0, 2)):
        executor.step(action)
    assert not executor.data.eq_active[weld]
    executor.step(A.pick_up("c0"))
    assert executor.data.eq_active[weld]
    for action in (A.retract(), A.change_shelf("s1", "s2"), A.extend(), A.put_down("c0")):
        executor.step(action)
    assert not executor.data.eq_active[weld]


def test_the_weld_engages_without_moving_the_can(instance0):
    executor = Executor(instance0)
    for action in (A.move(2, 0), A.extend(), A.move(0, 2)):
        executor.step(action)
    body = executor.scene.can_bodies["c0"]
    original = executor._engage
    jumps = []

    def engage_and_measure(can: str) -> None:
        before = executor.data.xpos[body].copy()
        original(can)
        mujoco.mj_step(executor.model, executor.data, nstep=10)
        jumps.append(np.linalg.norm(executor.data.xpos[body] - before))

    executor._engage = engage_and_measure
    executor.step(A.pick_up("c0"))
    assert executor.data.eq_active[executor.scene.welds["c0"]]
    assert jumps and jumps[0] < 1e-4


def test_a_footprint_holds_its_can_and_the_open_pads_and_the_frame_stands_outside_every_footprint(tmp_path):
    problem = generated(5, tmp_path)
    scene = build_scene(problem)
    layout, model = scene.layout, scene.model
    pad = model.geom("gantry/pad_left_collision").id
    for can, (size_x, size_y) in problem.can_sizes.items():
        outer = open_grip(layout, can) + 2 * model.geom_size[pad][0]
        assert outer < 0.5 * size_x * METRES_PER_UNIT
        assert model.geom_size[pad][1] < 0.5 * size_y * METRES_PER_UNIT
    for i in range(4):
        post = model.geom(f"post_{i}").id
        assert abs(model.geom_pos[post][0]) - model.geom_size[post][0] >= 0.5 * layout.shelf_width - 1e-12


def test_the_raised_hand_clears_every_cans_top_and_the_board_above(tmp_path):
    problem = generated(2, tmp_path)
    scene = build_scene(problem)
    data = scene.make_data()
    board = scene.layout.board_tops[problem.initial.working_shelf]
    for pad in scene.rig.grip_geoms:
        centre, half = data.geom_xpos[pad][2], scene.model.geom_size[pad][2]
        assert centre - half > board + CAN_HEIGHT + 0.005
        assert centre + half < board + CAN_HEIGHT + HEADROOM - 0.005
