"""The executor: reference plans mirrored step by step, sampled outcomes enacted, and planted faults caught where they happen."""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest

from tamp_mj import PhysicsError, Simulator, load_problem
from tamp_mj import actions as A
from tamp_mj.actions import boolean_parts, split
from tamp_mj.arms.gantry_layout import METRES_PER_UNIT
from tamp_mj.executor import Executor, consistency_rate
from tamp_mj.generator import GeneratorSpec, generate_instance
from tamp_mj.planners.reference import reference_plan
from tamp_mj.rddl_files import DOMAINS

HAND_PLAN = [A.extend(), A.move(2, 0), A.move(0, 1), A.pick_up("c0"), A.retract(), A.change_shelf("s1", "s2"), A.extend(), A.put_down("c0")]


def assert_mirrored_to_the_goal(problem) -> None:
    plan = reference_plan(problem)
    executor = Executor(problem)
    for index, action in enumerate(plan):
        record = executor.step(action)
        assert record.consistent, [str(m) for m in record.mismatches]
        assert record.settled, f"step {index} {record.action} did not settle"
    assert record.goal_reached and len(executor.records) == len(plan)
    assert executor.read_state().goal_reached()


@pytest.mark.parametrize("instance", [0, 1, 2, 3])
def test_the_reference_plan_reaches_the_goal_in_physics_agreeing_at_every_step(instance):
    assert_mirrored_to_the_goal(load_problem(instance))


@pytest.mark.parametrize("seed", range(20))
def test_the_reference_plan_is_mirrored_at_every_step_on_a_generated_instance(seed, tmp_path):
    spec = GeneratorSpec(n_shelves=2 + seed % 2, n_cans=2 + seed % 4)
    assert_mirrored_to_the_goal(load_problem(generate_instance(seed, tmp_path / "generated.rddl", spec)))


def test_the_hand_plan_for_instance_0_is_mirrored(instance0):
    records = Executor(instance0).run(HAND_PLAN)
    assert consistency_rate(records) == 1.0 and records[-1].goal_reached


def test_a_nudged_can_is_reported_at_the_step_it_moved(instance0):
    executor = Executor(instance0)
    assert executor.step(HAND_PLAN[0]).consistent
    address = executor.model.jnt_qposadr[executor.model.joint("can_c1").id]
    executor.data.qpos[address] += 2 * METRES_PER_UNIT
    mujoco.mj_forward(executor.model, executor.data)
    record = executor.step(HAND_PLAN[1])
    assert [(m.step, m.fluent) for m in record.mismatches] == [(1, "x_position_c(c1)")]
    assert record.mismatches[0].predicted == pytest.approx(4.0)
    assert record.mismatches[0].physical == pytest.approx(6.0, abs=0.05)


def test_a_held_can_that_slips_without_its_weld_is_reported_at_the_step_it_slipped(instance0):
    executor = Executor(instance0)
    for action in HAND_PLAN[:4]:
        assert executor.step(action).consistent
    # The fault: no weld, and pads that cannot hold by friction either.
    executor.data.eq_active[executor.scene.welds["c0"]] = 0
    pads = list(executor.rig.grip_geoms)
    executor.model.geom_priority[pads] = 1
    executor.model.geom_friction[pads] = 0.0
    record = executor.step(HAND_PLAN[4])
    fluents = {m.fluent for m in record.mismatches}
    assert record.step == 4
    assert {"holding(c0)", "on-shelf(c0, s1)", "y_position_c(c0)"} <= fluents


def domain_without_the_arms_x_sweep(tmp_path):
    text = DOMAINS["deterministic"].read_text()
    sweep = re.compile(
        r"\n\s*\| \(exists_\{\?o : can\} \[on-working-shelf\(\?o\)\n\s*// the arm's sweep.*?"
        r"\(y_position_c\(\?o\) < y_position_a\)\)\]\)",
        re.S,
    )
    changed, count = sweep.subn("", text)
    assert count == 1
    path = tmp_path / "domain_without_sweep.rddl"
    path.write_text(changed)
    return path


def test_an_arm_driven_through_a_can_by_a_domain_without_that_collision_check_is_reported(instance0, tmp_path):
    plan = [A.extend(), A.move(0, 3), A.move(3, 0)]  # the last move sweeps the arm across c0 at (2, 2)
    assert Executor(instance0).run(plan)[-1].outcome == "move_x blocked"  # the real domain refuses it
    broken = load_problem(0, domain_without_the_arms_x_sweep(tmp_path))
    records = Executor(broken).run(plan)
    assert [r.consistent for r in records] == [True, True, False]
    assert "x_position_c(c0)" in {m.fluent for m in records[2].mismatches}


def first_seed_with_a_failed_pick_up(problem, plan) -> int:
    """The first seed whose noise makes a pick-up fail with its conditions met, found in the fast symbolic simulator."""
    for seed in range(200):
        sim = Simulator(problem, seed=seed)
        for action in plan:
            transition = sim.step(action)
            lifted = [split(name) for name in boolean_parts(action)]
            if lifted and lifted[0][0] == "pick-up":
                can = lifted[0][1][0]
                index = problem.cans.index(can)
                if transition.fluents["pick-up-conditions"][index] and not transition.fluents["pick-up-success"][index]:
                    return seed
    raise AssertionError("no seed in 0..199 samples a failed pick-up")


def test_a_stochastic_failed_pick_up_closes_on_air_and_physics_agrees(instance0_stochastic):
    plan = reference_plan(instance0_stochastic)
    seed = first_seed_with_a_failed_pick_up(instance0_stochastic, plan)
    records = Executor(instance0_stochastic, seed=seed).run(plan)
    failed = [r for r in records if r.outcome == "failed: closed on air"]
    assert failed, f"seed {seed}: the executor did not enact the sampled failure"
    assert all(r.consistent for r in records)
    assert not failed[0].physical["holding(c0)"] and failed[0].physical["on-shelf(c0, s1)"]


def test_a_noisy_move_goes_to_the_sampled_position_and_physics_agrees(instance0_stochastic):
    executor = Executor(instance0_stochastic, seed=3)
    record = executor.step(A.move(2, 0))
    assert record.consistent
    assert record.predicted["x_position_a"] != pytest.approx(2.0, abs=1e-3)  # noise moved it elsewhere
    assert record.physical["x_position_a"] == pytest.approx(record.predicted["x_position_a"], abs=0.02)


def test_a_blown_up_simulation_raises_a_physics_error_naming_the_step(instance0):
    executor = Executor(instance0)
    executor.model.opt.timestep = 0.005
    executor.model.actuator_gainprm[:, 0] *= 1e4
    executor.model.actuator_biasprm[:, 1:3] *= 1e4
    with pytest.raises(PhysicsError, match=r"step \d+ \("):
        executor.run(HAND_PLAN)


def test_the_executor_is_deterministic_given_a_seed(instance0_stochastic):
    plan = reference_plan(instance0_stochastic)
    runs = [[r.physical for r in Executor(instance0_stochastic, seed=5).run(plan)] for _ in range(2)]
    assert runs[0] == runs[1]
    assert np.isfinite([v for step in runs[0] for v in step.values() if not isinstance(v, bool)]).all()


def test_resync_keeps_agreeing_fluents_as_predicted_and_takes_disagreeing_ones_from_physics(instance0):
    executor = Executor(instance0)
    executor.step(HAND_PLAN[0])
    address = executor.model.jnt_qposadr[executor.model.joint("can_c1").id]
    executor.data.qpos[address] += 2 * METRES_PER_UNIT
    mujoco.mj_forward(executor.model, executor.data)
    executor.step(HAND_PLAN[1])
    state = executor.resync()
    assert state.arm_x == 2.0 and state.cans["c0"].x == 2.0  # agreed: exactly the prediction
    assert state.cans["c1"].x == pytest.approx(6.0, abs=0.05)  # disagreed: where physics has it
    assert executor.simulator.state == state
