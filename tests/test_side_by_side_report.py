"""The side-by-side page: the paper's findings beside what each domain family's runs give, and the figures."""

from __future__ import annotations

import json

from tamp_mj.experiments.claims import findings, physics_check
from tamp_mj.experiments.grids import WEIGHTS
from tamp_mj.experiments.report import write_report


def run(domain, instance, weight, success, seed=0, steps=12, physics=None):
    spec = {"planner": "jaxplan-paper", "instance": instance, "domain": domain, "weight": weight, "lr": 0.1, "seed": seed}
    result = {"success": success, "steps": steps if success else 200}
    if physics is not None:
        result["physics"] = physics
    return {"spec": spec, "result": result}


CONSISTENT = {"goal_reached": True, "steps": 12, "consistent_steps": 12}
CONCURRENT = [run("concurrent", 2, w, False) for w in WEIGHTS if w != 1.0] + [
    run("concurrent", 2, 1.0, True, physics=CONSISTENT), run("concurrent", 2, 1.0, True, seed=1, physics=CONSISTENT),
    run("concurrent", 0, 1.0, True, physics={"goal_reached": True, "steps": 12, "consistent_steps": 11}),
    run("concurrent", 0, 1.0, False, seed=1), run("concurrent", 3, 1.0, False), run("concurrent-stochastic", 2, 1.0, False),
]
SEQUENTIAL = [run("deterministic", i, w, False) for i in (0, 2, 3) for w in WEIGHTS] + [run("stochastic", 2, 1.0, False)]


def test_the_findings_name_the_verdict_and_the_counts():
    found = findings(CONCURRENT, "concurrent")
    assert found["weight"].startswith("yes")
    assert found["instance 2"].startswith("yes") and "2: 2/2" in found["instance 2"]
    assert found["instance 3"] == "yes (0/1 runs on instance 3)"
    assert found["stochastic"] == "yes (0/1 stochastic runs, open loop)"
    assert findings(SEQUENTIAL, "sequential")["weight"].startswith("tied")
    assert physics_check(CONCURRENT) == (2, 3)


def test_the_report_puts_both_families_side_by_side(tmp_path):
    for name, records in (("sequential", SEQUENTIAL), ("concurrent", CONCURRENT)):
        (tmp_path / f"{name}_scaled.jsonl").write_text("\n".join(json.dumps(r) for r in records) + "\n")
    text = write_report(tmp_path, "scaled").read_text()
    assert "| the paper found | sequential domain here | concurrent domain here |" in text
    assert "2 of 3 reached the goal there with every step consistent" in text
    for figure in ("fig7_side_by_side", "weights_instance2_side_by_side", "fig8_side_by_side"):
        assert (tmp_path / f"{figure}_scaled.png").stat().st_size > 0
    assert "| concurrent domain | 1/2, 12.0 steps | - | 2/2, 12.0 steps | 0/1 |" in text


def test_every_goal_reaching_plan_is_checked_in_physics_and_a_blow_up_is_recorded_beside_the_plan(instance0, monkeypatch, tmp_path):
    from physics_faults import blow_up_after
    from test_episode import HAND_PLAN

    from tamp_mj.experiments import tasks
    from tamp_mj.experiments.records import read_records
    from tamp_mj.experiments.sweep import run_sweep
    from tamp_mj.planners import PlanResult

    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warning to MUJOCO_LOG.TXT in the working directory
    plan = PlanResult("fixed", list(HAND_PLAN), 0.0, {"success": True, "steps": len(HAND_PLAN)})
    monkeypatch.setattr(tasks, "_plan", lambda spec: (instance0, plan))
    path = tmp_path / "concurrent_scaled.jsonl"
    # Not the best configuration's weight: every goal-reaching plan is executed in physics.
    run_sweep(tasks.plan_and_execute, [run("deterministic", 0, 0.05, True)["spec"]], path, processes=1)
    blow_up_after(monkeypatch, 5)
    run_sweep(tasks.plan_and_execute, [run("deterministic", 0, 1.0, True)["spec"]], path, processes=1)
    good, blown = (r["result"] for r in sorted(read_records(path), key=lambda r: r["spec"]["weight"]))
    assert good["success"] and good["physics"] == {"goal_reached": True, "steps": 8, "consistent_steps": 8, "stop": "goal"}
    assert blown["success"] and "error" not in blown
    assert blown["physics"]["goal_reached"] is False and blown["physics"]["steps"] == 5
    assert blown["physics"]["stop"] == "physics_failed" and "body can_c1" in blown["physics"]["error"]
    assert physics_check(read_records(path)) == (1, 2)
    assert findings(read_records(path), "sequential")["instance 2"] == "no (best configuration, solved per instance: 0: 1/1)"


def random_run(domain, instance, success, seed=0, steps=150):
    spec = {"planner": "random", "instance": instance, "domain": domain, "seed": seed}
    return {"spec": spec, "result": {"success": success, "steps": steps if success else 200}}


RANDOM = [random_run("concurrent", 2, True), random_run("concurrent", 2, False, seed=1), random_run("concurrent", 0, False),
          random_run("deterministic", 2, False), random_run("stochastic", 2, False), random_run("concurrent-stochastic", 2, True)]


def test_the_report_has_a_random_plan_row_in_the_findings_and_in_every_success_table(tmp_path):
    for name, records in (("sequential", SEQUENTIAL), ("concurrent", CONCURRENT), ("random", RANDOM),
                          ("best", [run("deterministic", 2, 1.0, False)])):
        (tmp_path / f"{name}_scaled.jsonl").write_text("\n".join(json.dumps(r) for r in records) + "\n")
    text = write_report(tmp_path, "scaled").read_text()
    findings_row = next(line for line in text.splitlines() if line.startswith("| *a random plan*"))
    assert "| solved per instance: 2: 0/1; stochastic: 0/1 |" in findings_row
    assert "| solved per instance: 0: 0/1, 2: 1/2; stochastic: 1/1 |" in findings_row
    assert "| random plan (200 steps, open loop), concurrent domain | 0/1 | - | 1/2, 150.0 steps | - |" in text
    # The sequential domains' own tables (Fig. 8 and the stochastic one) carry the row too.
    assert text.count("| random plan (200 steps, open loop) | - | - | 0/1 | - |") == 2
