"""The Kinova Jaco executes plans: the paper's instances mirrored step by step, every Jaco scene healthy,
and each step the Jaco cannot do reported as what it is."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from tamp_mj import InstanceError, load_problem, run
from tamp_mj import actions as A
from tamp_mj.arms.jaco import ARM_JOINTS, PREFIX
from tamp_mj.arms.limits import JACO_MAX_SCALE, JACO_REACH_SPAN, jaco_scale
from tamp_mj.executor import Executor
from tamp_mj.generator import SPACE, generate_instance
from tamp_mj.planners.reference import reference_plan
from tamp_mj.scene import build_scene

from bumps import bumped_before_replanning, push
from layouts import write_instance
from realisation import assert_mirrored

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("instance", [0, 1, 2, 3])
def test_the_reference_plan_reaches_the_goal_with_the_jaco_agreeing_at_every_step(instance):
    assert_mirrored(load_problem(instance))


def test_the_scale_fits_the_run_from_the_safe_position_to_the_back_edge_into_the_jacos_reach(tmp_path):
    assert jaco_scale(load_problem(0)) == JACO_MAX_SCALE  # 15 units at 5 cm: 0.75 m of a 0.84 m band
    deep = load_problem(write_instance(tmp_path / "deep.rddl", [(0, 1.0, 1.0, 1.0, 1.0), (1, 2.0, 15.0, 1.0, 1.0)], size=(5.0, 20.0)))
    scale = jaco_scale(deep)
    assert scale == pytest.approx(JACO_REACH_SPAN / (20.0 - deep.safe_y)) and scale < JACO_MAX_SCALE
    assert build_scene(deep, "jaco").layout.shelf_depth == pytest.approx(20.0 * scale)


HEALTH_SCENES = [0, 1, 2, 3, ("6 shelves", 0), ("5 x 20", 0), ("deep cans", 0), ("wide cans", 1), ("touching on edges", 0)]


@pytest.mark.parametrize("instance", HEALTH_SCENES, ids=str)
def test_every_jaco_scene_is_healthy_at_rest_and_under_joint_noise(instance, tmp_path):
    if isinstance(instance, tuple):
        region, seed = instance
        problem = load_problem(generate_instance(seed, tmp_path / "drawn.rddl", SPACE[region]))
    else:
        problem = load_problem(instance)
    scene = build_scene(problem, "jaco")
    model, data = scene.model, scene.make_data()
    start = {can: data.xpos[body].copy() for can, body in scene.can_bodies.items()}
    mujoco.mj_step(model, data, nstep=int(round(2.0 / model.opt.timestep)))
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    for can, body in scene.can_bodies.items():
        assert np.linalg.norm(data.xpos[body] - start[can]) < 0.0005, can
    assert min((float(data.contact.dist[i]) for i in range(data.ncon)), default=0.0) > -0.001
    rng = np.random.default_rng(HEALTH_SCENES.index(instance))
    joints = [model.joint(PREFIX + j).id for j in ARM_JOINTS]
    for _ in range(3):
        noisy = scene.make_data()
        for joint in joints:
            low, high = model.jnt_range[joint] if model.jnt_limited[joint] else (-np.pi, np.pi)
            noisy.qpos[model.jnt_qposadr[joint]] = rng.uniform(low, high)
        mujoco.mj_step(model, noisy, nstep=250)
        assert np.all(np.isfinite(noisy.qpos)) and np.all(np.isfinite(noisy.qvel))


def test_a_can_too_thin_for_the_jacos_fingers_is_refused_naming_the_file_and_the_fluent(tmp_path):
    path = write_instance(tmp_path / "thin.rddl", [(0, 2.0, 2.0, 1.0, 0.5), (1, 4.0, 4.0, 1.0, 1.0)])
    problem = load_problem(path)
    with pytest.raises(InstanceError, match=r"SIZE_Y_c\(c0\): 0.5 units is too small for the Jaco's hand") as refused:
        build_scene(problem, "jaco")
    assert str(path) in str(refused.value)
    with pytest.raises(InstanceError, match=r"SIZE_Y_c\(c0\): 0.5 units is too small for the Jaco's hand"):
        load_problem(path, arm="jaco")
    build_scene(problem, "gantry")  # the gantry's pads fit
    load_problem(path, arm="gantry")


def test_a_can_pushed_between_steps_is_reported_at_the_step_it_moved(instance0):
    executor = Executor(instance0, arm="jaco")
    assert executor.step(A.move(2, 0)).consistent
    address = executor.model.jnt_qposadr[executor.model.joint("can_c1").id]
    executor.data.qpos[address] += 2 * executor.scene.layout.scale
    mujoco.mj_forward(executor.model, executor.data)
    record = executor.step(A.extend())
    assert [(m.step, m.fluent) for m in record.mismatches] == [(1, "x_position_c(c1)")]


def test_regrasp_cycles_leave_a_carried_can_where_the_domain_says_instead_of_adding_up_its_pushes(instance0):
    # Each grasp pushes the can ~0.85 mm towards the carriage; aimed by the RDDL state alone, four cycles of
    # put-down, pick-up and a carry off the shelf and back left it 0.058 units off, growing 0.013 a cycle.
    executor = Executor(instance0, arm="jaco")
    approach = (A.move(2, 0), A.extend(), A.move(0, 2), A.pick_up("c0"), A.retract(), A.extend(), A.move(0, 0.2))
    assert all(executor.step(action).consistent for action in approach)
    errors = []
    for _ in range(4):
        for action in (A.put_down("c0"), A.pick_up("c0"), A.retract(), A.extend(), A.move(0, 0.2)):
            record = executor.step(action)
            assert record.consistent
            if "put-down___c0" in action:
                errors.append([record.physical[f] - record.predicted[f] for f in ("x_position_c(c0)", "y_position_c(c0)")])
    errors = np.array(errors)
    assert np.abs(errors).max() < 0.02
    assert np.abs(errors[-1] - errors[1]).max() < 0.004  # no growth once the first regrasp has settled


def test_a_can_pushed_just_before_its_pick_up_is_reported_at_the_pick_up_not_tidied_away_by_the_hand(instance0):
    # The hand aims at a can where physics shows it only within SEEN_LIMIT; 0.3 units off, it works at the
    # predicted place, so the push stays visible (grabbing the can where it stood would centre it on the arm).
    executor = Executor(instance0, arm="jaco")
    for action in (A.move(2, 0), A.extend(), A.move(0, 2)):
        assert executor.step(action).consistent
    push(executor, "c0", 0.3)
    record = executor.step(A.pick_up("c0"))
    assert "x_position_c(c0)" in {m.fluent for m in record.mismatches}


def test_a_can_dropped_from_the_hand_is_reported_at_the_step_it_fell(instance0):
    executor = Executor(instance0, arm="jaco")
    for action in (A.move(2, 0), A.extend(), A.move(0, 2), A.pick_up("c0")):
        assert executor.step(action).consistent
    executor.data.eq_active[executor.scene.welds["c0"]] = 0
    fingers = list(executor.rig.grip_geoms)
    executor.model.geom_priority[fingers] = 1
    executor.model.geom_friction[fingers] = 0.0
    record = executor.step(A.retract())
    assert record.step == 4
    assert {"holding(c0)", "y_position_c(c0)"} <= {m.fluent for m in record.mismatches}


def test_a_board_lowered_into_the_arms_path_is_refused_before_the_step_naming_the_fluent(instance0):
    executor = Executor(instance0, arm="jaco")
    for action in (A.move(2, 0), A.extend()):
        assert executor.step(action).consistent
    clearance = executor.rig.clearance.model  # the planner's copy of the scene: what it checks against
    for model in (executor.model, clearance):
        model.geom_pos[executor.scene.board_geoms["s2"], 2] -= 0.3
    record = executor.step(A.move(0, 2))
    assert record.outcome == "collision with board s2"
    assert record.mismatches[0].fluent == "y_position_a" and record.mismatches[0].when == "refused: collision with board s2"
    assert not record.consistent


def test_the_jaco_is_deterministic_and_its_ik_cached(instance0):
    first, second = Executor(instance0, arm="jaco"), Executor(instance0, arm="jaco")
    plan = reference_plan(instance0)[:4]
    a, b = first.run(plan), second.run(plan)
    assert [r.physical for r in a] == [r.physical for r in b]
    solves = second.rig.ik.solves
    Executor(instance0, scene=second.scene).run(plan)
    assert second.rig.ik.solves == solves  # the same scene's rig solved every waypoint already


def test_the_command_line_refuses_a_can_too_thin_for_the_jacos_hand_in_one_line(tmp_path):
    path = write_instance(tmp_path / "thin.rddl", [(0, 2.0, 2.0, 0.5, 1.0), (1, 4.0, 4.0, 1.0, 1.0)])
    done = subprocess.run(
        [sys.executable, "-m", "tamp_mj.run", f"instance={path}", "arm=jaco", f"out={tmp_path / 'out'}", "render=false"],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert str(path) in lines[0] and "SIZE_X_c(c0): 0.5 units is too small for the Jaco's hand" in lines[0]
    assert not (tmp_path / "out" / "report.json").exists()


def test_a_grasp_whose_fingers_would_hit_a_neighbour_is_refused_at_its_step_naming_holding(tmp_path):
    # The domain lets c1 stand 0.2 units (1 cm) beside c0; the Jaco's open fingers reach 2 cm past a can's side.
    path = write_instance(tmp_path / "close.rddl", [(0, 2.0, 2.0, 1.0, 1.0), (0, 3.2, 2.0, 1.0, 1.0), (1, 6.0, 6.0, 1.0, 1.0)])
    executor = Executor(load_problem(path), arm="jaco")
    for action in (A.move(2, 0), A.extend(), A.move(0, 2)):
        assert executor.step(action).consistent
    record = executor.step(A.pick_up("c0"))
    assert record.outcome == "collision with can c1"
    assert record.mismatches[0].fluent == "holding(c0)" and record.mismatches[0].when == "refused: collision with can c1"
    assert not record.physical["holding(c0)"] and record.physical["on-shelf(c0, s1)"]  # nothing was sent


def test_the_physics_environment_runs_the_jaco_when_asked(tmp_path):
    import gymnasium as gym

    import tamp_mj.envs  # noqa: F401  (registers the environments)

    env = gym.make("tamp_mj/CanStoragePhysics-v0", instance=0, arm="jaco")
    env.reset(seed=0)
    assert env.unwrapped.world.scene.arm_name == "jaco"
    _, _, terminated, truncated, info = env.step(env.unwrapped.actions.encode(A.move(2, 0)))
    assert info["mirror"]["consistent"] and not (terminated or truncated)
    with pytest.raises(ValueError, match="arm: unknown arm 'kuka'"):
        gym.make("tamp_mj/CanStoragePhysics-v0", instance=0, arm="kuka")


def faulty_before(step: int, plant) -> type[Executor]:
    """An executor that plants a fault in physics once, just before step `step` is predicted."""

    class Faulty(Executor):
        def step(self, action):
            if len(self.records) == step:
                plant(self)
            return super().step(action)

    return Faulty


def drop(executor: Executor) -> None:
    """The held can's weld off and frictionless fingers: the hand can no longer hold it."""
    executor.data.eq_active[executor.scene.welds["c0"]] = 0
    fingers = list(executor.rig.grip_geoms)
    executor.model.geom_priority[fingers] = 1
    executor.model.geom_friction[fingers] = 0.0


def lower_board_s2(executor: Executor) -> None:
    """Board s2 lowered 30 cm, into the slab the arm swings in over s1, in physics and in the planner's copy."""
    for model in (executor.model, executor.rig.clearance.model):
        model.geom_pos[executor.scene.board_geoms["s2"], 2] -= 0.3


def run_closed_loop(monkeypatch, tmp_path, executor: type[Executor], *extra: str):
    monkeypatch.setattr(run, "Executor", executor)
    options = run.parse_args(["instance=0", "arm=jaco", "replan=1", "render=false", f"out={tmp_path}", *extra])
    return run.execute(options, log=lambda *a, **k: None)


def test_with_replan_1_a_can_pushed_before_replanning_is_caught_at_its_step_and_the_jaco_replans_to_the_goal(monkeypatch, tmp_path):
    result = run_closed_loop(monkeypatch, tmp_path, bumped_before_replanning(3))
    late = [m for r in result.records for m in r.mismatches]
    assert [(m.step, m.fluent, m.when) for m in late] == [(2, "x_position_c(c1)", "before replanning")]
    assert result.goal_reached and result.goal_reached_in_physics and not result.success
    assert run.report(result)["arm"] == "jaco"


def test_with_replan_1_a_can_dropped_from_the_hand_is_caught_at_the_step_it_fell(monkeypatch, tmp_path):
    result = run_closed_loop(monkeypatch, tmp_path, faulty_before(4, drop), "on_mismatch=stop")
    first = next(r for r in result.records if not r.consistent)
    assert first.step == 4 and "holding(c0)" in {m.fluent for m in first.mismatches}


def test_with_replan_1_a_board_moved_into_the_arms_path_is_refused_at_its_step(monkeypatch, tmp_path):
    result = run_closed_loop(monkeypatch, tmp_path, faulty_before(1, lower_board_s2), "on_mismatch=stop")
    first = next(r for r in result.records if not r.consistent)
    assert first.step == 1 and first.outcome == "collision with board s2"
    assert first.mismatches[0].when == "refused: collision with board s2"
