"""The mirror never reports an agreement it did not see: a can pushed between steps, a NaN reading, a strict report.json."""

from __future__ import annotations

import json
import math

import mujoco
import pytest

from tamp_mj import PreconditionError, run
from tamp_mj import actions as A
from tamp_mj import executor as executor_module
from tamp_mj.executor import Executor, compare
from tamp_mj.layout import METRES_PER_UNIT
from tamp_mj.output_dir import write_json


def push(executor: Executor, can: str, units: float) -> None:
    """Moves a can in x, as a bump between two steps would."""
    address = executor.model.jnt_qposadr[executor.model.joint(f"can_{can}").id]
    executor.data.qpos[address] += units * METRES_PER_UNIT
    mujoco.mj_forward(executor.model, executor.data)


def test_resync_records_a_can_pushed_after_the_step_was_checked_before_adopting_it(instance0):
    executor = Executor(instance0)
    record = executor.step(A.extend())
    assert record.consistent
    push(executor, "c1", 2.0)
    state = executor.resync()
    assert not record.consistent  # the record the caller holds now shows it
    [late] = record.mismatches
    assert (late.step, late.fluent, late.predicted, late.when) == (0, "x_position_c(c1)", 4.0, "before replanning")
    assert late.physical == pytest.approx(6.0, abs=0.05) and state.cans["c1"].x == pytest.approx(6.0, abs=0.05)


def test_resync_does_not_record_a_disagreement_twice(instance0):
    executor = Executor(instance0)
    push(executor, "c1", 2.0)
    record = executor.step(A.extend())
    assert [m.fluent for m in record.mismatches] == ["x_position_c(c1)"]
    executor.resync()
    assert [m.fluent for m in record.mismatches] == ["x_position_c(c1)"]


def test_a_push_between_steps_with_replan_1_counts_against_the_runs_agreement(monkeypatch, tmp_path):
    class BumpedOnce(Executor):
        bumped = False

        def resync(self):
            if not BumpedOnce.bumped and len(self.records) == 3:
                BumpedOnce.bumped = True
                push(self, "c1", 2.0)
            return super().resync()

    monkeypatch.setattr(run, "Executor", BumpedOnce)
    result = run.execute(run.parse_args(["instance=0", "replan=1", "render=false", f"out={tmp_path}"]), log=lambda *a, **k: None)
    late = [m for r in result.records for m in r.mismatches]
    assert [(m.step, m.fluent, m.when) for m in late] == [(2, "x_position_c(c1)", "before replanning")]
    assert result.goal_reached and not result.success  # the goal is reached, but the mirror did not agree throughout


def test_a_nan_reading_is_a_disagreement():
    [mismatch] = compare(4, {"x_position_c(c0)": 2.0, "holding(c0)": False}, {"x_position_c(c0)": math.nan, "holding(c0)": False})
    assert mismatch.fluent == "x_position_c(c0)" and math.isnan(mismatch.physical)


def test_a_run_whose_physics_reads_nan_fails_and_writes_strict_json(monkeypatch, tmp_path):
    real = executor_module.read_fluents

    def reads_nan(scene, data):
        values = real(scene, data)
        values["x_position_c(c2)"] = math.nan
        return values

    monkeypatch.setattr(executor_module, "read_fluents", reads_nan)
    assert run.main(["instance=0", "render=false", f"out={tmp_path}"]) == 1
    text = (tmp_path / "report.json").read_text()
    report = json.loads(text, parse_constant=lambda token: pytest.fail(f"report.json holds {token}"))
    assert report["consistency_rate"] == 0.0 and not report["success"]
    assert report["records"][0]["mismatches"][0] == {"fluent": "x_position_c(c2)", "predicted": 1.0, "physical": None, "when": "after the step"}


def test_write_json_turns_every_non_finite_number_into_null(tmp_path):
    import numpy as np

    write_json(tmp_path / "r.json", {"a": math.inf, "b": [np.float64("nan"), np.int64(3)], "c": -math.inf})
    assert json.loads((tmp_path / "r.json").read_text()) == {"a": None, "b": [None, 3], "c": None}


def test_the_executor_refuses_a_nan_move_and_goes_on_from_where_it_was(instance0):
    executor = Executor(instance0)
    executor.step(A.extend())
    with pytest.raises(PreconditionError, match="move_x: must be a finite number, got nan"):
        executor.step({"move_x": math.nan})
    assert len(executor.records) == 1
    record = executor.step(A.move(2, 0))
    assert record.consistent and record.predicted["x_position_a"] == 2.0
