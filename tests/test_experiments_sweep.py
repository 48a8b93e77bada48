"""Sweeps resume from their JSONL file, and the report's tables count a failed run as the paper does."""

from __future__ import annotations

import json

from tamp_mj.experiments.figures import NO_PLAN, markdown_weight_table, plan_length_per_weight
from tamp_mj.experiments.records import read_records
from tamp_mj.experiments.report import write_report
from tamp_mj.experiments.sweep import run_sweep


def fake_run(spec):
    if spec["x"] < 0:
        raise ValueError("negative")
    return {"success": spec["x"] % 2 == 0, "steps": 10 + spec["x"]}


def test_an_interrupted_sweep_resumes_where_it_stopped(tmp_path):
    path = tmp_path / "sweep.jsonl"
    assert run_sweep(fake_run, [{"x": i} for i in range(3)], path, processes=1) == 3
    with path.open("a") as handle:
        handle.write('{"spec": {"x": 3}, "resu')  # a line cut off by an interruption
    assert run_sweep(fake_run, [{"x": i} for i in range(5)], path, processes=1) == 2
    assert sorted(r["spec"]["x"] for r in read_records(path)) == [0, 1, 2, 3, 4]
    assert run_sweep(fake_run, [{"x": i} for i in range(5)], path, processes=1) == 0


def test_a_failing_run_is_recorded_with_its_error_and_the_sweep_goes_on(tmp_path):
    path = tmp_path / "sweep.jsonl"
    assert run_sweep(fake_run, [{"x": -1}, {"x": 2}], path, processes=1) == 2
    records = {r["spec"]["x"]: r["result"] for r in read_records(path)}
    assert records[-1] == {"error": "ValueError: negative"} and records[2]["success"]


def test_sweeps_run_in_parallel_worker_processes(tmp_path):
    path = tmp_path / "sweep.jsonl"
    assert run_sweep(fake_run, [{"x": i} for i in range(4)], path, processes=2) == 4
    assert sorted(r["spec"]["x"] for r in read_records(path)) == [0, 1, 2, 3]


def _record(weight, success, steps, domain="deterministic"):
    spec = {"planner": "jaxplan-paper", "instance": 0, "domain": domain, "weight": weight, "lr": 0.1, "seed": 0}
    return {"spec": spec, "result": {"success": success, "steps": steps}}


def test_a_run_that_missed_the_goal_counts_as_200_steps_in_the_weight_table():
    table = plan_length_per_weight([_record(1.0, True, 20), _record(1.0, False, 37), _record(0.1, False, 5)])
    assert table["deterministic"][1.0] == ((20 + NO_PLAN) / 2, 2)
    assert table["deterministic"][0.1] == (NO_PLAN, 1)
    assert "| 1 | 110.0 (2)" in markdown_weight_table(table)


def test_the_report_writes_its_figures_and_tables(tmp_path):
    lines = [_record(1.0, True, 20), _record(10.0, False, 200, "stochastic")]
    (tmp_path / "paper_scaled.jsonl").write_text("\n".join(json.dumps(r) for r in lines) + "\n")
    page = write_report(tmp_path, "scaled")
    assert (tmp_path / "fig7_weight_scaled.png").stat().st_size > 0
    assert "200.0 (1)" in page.read_text()


def fake_planner(problem, state, seed, options):
    from tamp_mj.actions import move
    from tamp_mj.planners.base import PlanResult

    return PlanResult("fake", [move(dx=0.5)] * 3, 0.0)


def test_a_closed_loop_episode_replans_every_k_steps_and_an_open_loop_one_plans_once(monkeypatch):
    from tamp_mj.experiments.closed_loop import run_episode
    from tamp_mj.planners import PLANNERS

    monkeypatch.setitem(PLANNERS, "fake", "test_experiments_sweep:fake_planner")
    spec = {"planner": "fake", "instance": 0, "domain": "stochastic", "seed": 0}
    closed = run_episode({**spec, "replan": 2})
    assert not closed["success"] and closed["plans"] == 100 and closed["steps"] == 200
    opened = run_episode({**spec, "replan": 0})
    assert not opened["success"] and opened["plans"] == 1


def test_the_report_has_the_weight_sweep_by_concurrency_limit_and_the_episode_medians(tmp_path):
    sweep = [_record(1.0, True, 20), {**_record(1.0, False, 200), "spec": {**_record(1.0, False, 200)["spec"], "max_nondef": 1}}]
    (tmp_path / "weights_scaled.jsonl").write_text("\n".join(json.dumps(r) for r in sweep) + "\n")
    episodes = [
        {"spec": {"planner": "jaxplan-guided", "instance": 0, "domain": "stochastic", "seed": s, "replan": 1},
         "result": {"success": s < 3, "steps": 10 * (s + 1)}}
        for s in range(4)
    ]
    (tmp_path / "episodes_scaled.jsonl").write_text("\n".join(json.dumps(r) for r in episodes) + "\n")
    text = write_report(tmp_path, "scaled").read_text()
    assert "| 1 | 20.0 (1) | 200.0 (1) |" in text
    assert "| jaxplan-guided closed loop (replan every 1) | 3/4, 20.0 median steps |" in text
