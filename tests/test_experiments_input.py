"""The experiments command on bad input: options that cannot work, results files with lines that are no records, and Ctrl-C."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tamp_mj.errors import RecordError
from tamp_mj.experiments.__main__ import main
from tamp_mj.experiments.records import read_results
from child_output import stderr_until

ROOT = Path(__file__).resolve().parent.parent


def record(number: int, success: bool, **spec) -> dict:
    """A best-configuration run's record on instance `number`, as a sweep appends it."""
    return {"spec": {"planner": "jaxplan-paper", "domain": "deterministic", "instance": number, "weight": 1.0, "lr": 0.1,
                     "seed": 0, **spec}, "result": {"success": success, "steps": 12 if success else 200}, "wall_seconds": 1.0}


def test_an_address_without_the_ray_backend_is_refused_with_status_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as caught:
        main(["run", "--address", "ray://head:10001", "--out", str(tmp_path / "out")])
    assert caught.value.code == 2 and "--address: needs --backend ray" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_the_ray_backend_without_ray_is_refused_before_the_out_folder_is_made(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import fails as if the extra were not installed
    assert main(["run", "--backend", "ray", "--only", "best", "--out", str(tmp_path / "out")]) == 2
    assert "error: --backend: ray is not installed" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_lines_that_are_no_json_are_named_counted_and_left_out_of_the_report(tmp_path, capsys):
    lines = [json.dumps(record(0, False)), json.dumps(record(1, True))[:40], "garbage", json.dumps(record(2, True)), ""]
    (tmp_path / "best_scaled.jsonl").write_text("\n".join(lines))
    assert read_results(tmp_path / "best_scaled.jsonl") == ([record(0, False), record(2, True)], [2, 3])
    assert main(["report", "--out", str(tmp_path)]) == 0
    error = capsys.readouterr().err
    assert f"{tmp_path / 'best_scaled.jsonl'}:2: not a JSON record" in error and f"{tmp_path / 'best_scaled.jsonl'}:3:" in error
    page = (tmp_path / "results_scaled.md").read_text()
    assert "2 lines that are no JSON record are left out of every count below:** best_scaled.jsonl:2, best_scaled.jsonl:3" in page


@pytest.mark.parametrize("line, field", [
    ("[1, 2]", "record"), ('{"spec": {}, "result": {}}', "spec.planner"), ('{"result": {}, "spec": 3}', "spec"),
    (json.dumps({"spec": record(0, True)["spec"]}), "result"),
    (json.dumps({**record(0, True), "result": {"success": "yes", "steps": 3}}), "result.success"),
    (json.dumps({**record(0, True), "result": {"success": True}}), "result.steps"),
    (json.dumps(record(0, True, instance="2")), "spec.instance"),
    (json.dumps(record(0, True, weight=None)), "spec.weight"),
    (json.dumps({**record(0, True), "result": {"success": True, "steps": 3, "physics": {"steps": 3}}}), "result.physics.goal_reached"),
])
def test_a_json_line_that_is_no_record_is_an_error_naming_file_line_and_field_before_any_figure(line, field, tmp_path, capsys):
    (tmp_path / "best_scaled.jsonl").write_text(json.dumps(record(0, True)) + "\n" + line + "\n")
    with pytest.raises(RecordError) as caught:
        read_results(tmp_path / "best_scaled.jsonl")
    assert (caught.value.line, caught.value.field) == (2, field)
    assert main(["report", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err.startswith(f"error: {tmp_path / 'best_scaled.jsonl'}:2: {field}: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["best_scaled.jsonl"]  # no figure, no page


SLOW_GC_SWEEP = textwrap.dedent("""
    import gc, runpy, signal, sys, time
    from tamp_mj.experiments import grids, tasks

    signal.signal(signal.SIGINT, signal.default_int_handler)  # even where a shell starting background jobs ignores it

    def collector(phase, info):  # as JAX's _xla_gc_callback, but slow: a Ctrl-C lands inside it
        if phase == "start":
            print("collecting", file=sys.stderr, flush=True)
            time.sleep(1.0)

    def run(spec):
        gc.callbacks.append(collector)
        while True:
            gc.collect()
            time.sleep(0.3)

    grids.best_config = lambda scale: [{"planner": "stand-in", "seed": 0}]
    tasks.plan_once = run
    sys.argv = ["tamp_mj.experiments", "run", "--only", "best", "--processes", "1", "--out", sys.argv[1]]
    runpy.run_module("tamp_mj.experiments", run_name="__main__")
""")


def test_ctrl_c_while_jax_collects_garbage_stops_an_inline_sweep_with_one_line_and_status_130(tmp_path):
    child = subprocess.Popen([sys.executable, "-c", SLOW_GC_SWEEP, str(tmp_path / "out")], cwd=ROOT, stderr=subprocess.PIPE,
                             stdout=subprocess.PIPE)
    seen = stderr_until(child, b"collecting", 60)
    assert b"collecting" in seen, seen.decode(errors="replace")
    child.send_signal(signal.SIGINT)
    try:
        seen += child.communicate(timeout=20)[1]
    except subprocess.TimeoutExpired:
        child.kill()
        seen += child.communicate()[1]
        pytest.fail(f"the sweep went on after Ctrl-C: {seen.decode(errors='replace')[-500:]}")
    said = [line for line in seen.decode().replace("\r", "\n").splitlines()
            if line.strip() and line != "collecting" and not line.startswith("best_scaled")]  # the stand-in's and the bar's
    assert child.returncode == 130 and said == ["interrupted, 0 runs kept"]


CRASHING_TEARDOWN_SWEEP = textwrap.dedent("""
    import atexit, faulthandler, runpy, sys
    from tamp_mj.experiments import grids, tasks

    def run(spec):
        atexit.register(faulthandler._sigsegv)  # a teardown that crashes, as issue 18 saw after an interrupt
        raise KeyboardInterrupt

    grids.best_config = lambda scale: [{"planner": "stand-in", "seed": 0}]
    tasks.plan_once = run
    sys.argv = ["tamp_mj.experiments", "run", "--only", "best", "--processes", "1", "--out", sys.argv[1]]
    runpy.run_module("tamp_mj.experiments", run_name="__main__")
""")


def test_an_interrupted_sweep_exits_130_without_the_interpreters_teardown(tmp_path):
    done = subprocess.run([sys.executable, "-c", CRASHING_TEARDOWN_SWEEP, str(tmp_path / "out")], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 130 and done.stderr.strip().splitlines()[-1] == "interrupted, 0 runs kept"
