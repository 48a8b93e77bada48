"""A sweep survives what happens to long runs: a worker killed, Ctrl-C, a results file cut off mid-line."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tamp_mj.errors import RunsLost
from tamp_mj.experiments.records import read_records
from tamp_mj.experiments.sweep import run_sweep

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sweep_jobs  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def test_a_killed_worker_is_reported_the_sweep_goes_on_and_the_next_sweep_retries_its_run(tmp_path, capsys):
    path = tmp_path / "sweep.jsonl"
    specs = [{"x": i, "marker": str(tmp_path / "marker")} for i in range(5)]
    with pytest.raises(RunsLost) as caught:
        run_sweep(sweep_jobs.dies_once, specs, path, processes=2)
    assert caught.value.recorded == 4 and '"x": 2' in str(caught.value)
    assert "killed by SIGKILL" in capsys.readouterr().err
    assert sorted(r["spec"]["x"] for r in read_records(path)) == [0, 1, 3, 4]
    assert run_sweep(sweep_jobs.dies_once, specs, path, processes=2) == 1
    assert sorted(r["spec"]["x"] for r in read_records(path)) == [0, 1, 2, 3, 4]


def test_a_cut_off_last_line_is_removed_from_the_results_file_on_resume(tmp_path):
    path = tmp_path / "sweep.jsonl"
    run_sweep(sweep_jobs.square, [{"x": 0}, {"x": 1}], path, processes=1)
    with path.open("a") as handle:
        handle.write('{"spec": {"x": 2}, "resu')
    assert run_sweep(sweep_jobs.square, [{"x": i} for i in range(3)], path, processes=1) == 1
    lines = path.read_text().splitlines()
    assert len(lines) == 3 and all(json.loads(line)["result"] for line in lines)


def test_ctrl_c_prints_one_line_with_the_runs_kept_and_no_traceback(tmp_path):
    code = (
        # Ctrl-C handled as in a terminal, even where the shell that started the tests ignores it (a background job).
        "import signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
        "import sys; sys.path.insert(0, 'tests'); import sweep_jobs; from tamp_mj.experiments import __main__ as m; "
        "m.EXPERIMENTS['slow'] = (sweep_jobs.slow_specs, sweep_jobs.slow); "
        f"sys.exit(m.main(['run', '--only', 'slow', '--processes', '2', '--out', {str(tmp_path)!r}]))"
    )
    env = {**os.environ, "PYTHONPATH": f"{ROOT}:{ROOT / 'tests'}"}
    process = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    results = tmp_path / "slow_scaled.jsonl"
    deadline = time.monotonic() + 120
    while len(read_records(results)) < 3 and time.monotonic() < deadline:
        time.sleep(0.1)
    # A terminal's Ctrl-C goes to the whole process group: the sweep and its workers.
    os.killpg(process.pid, signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    kept = len(read_records(results))
    assert process.returncode == 130 and "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1] == f"interrupted, {kept} runs kept" and 3 <= kept < 30


@pytest.mark.parametrize("args, message", [
    (["run", "--only", "nope"], "unknown experiment 'nope'"),
    (["run", "--processes", "0"], "must be at least 1"),
])
def test_the_experiments_command_refuses_bad_options_with_status_2(args, message):
    done = subprocess.run([sys.executable, "-m", "tamp_mj.experiments", *args], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr


@pytest.mark.parametrize("args, message", [
    (["report", "--out", "/proc/nowhere"], "error: --out: no results (*_scaled.jsonl) under /proc/nowhere; run the sweeps first"),
    (["run", "--out", "/proc/nowhere"], "error: --out: cannot create /proc/nowhere: No such file or directory"),
    (["report", "--out", "{file}"], "error: --out: {file} exists and is not a directory"),
    (["run", "--out", "{file}"], "error: --out: {file} exists and is not a directory"),
    (["report", "--out", "{empty}"], "error: --out: no results (*_scaled.jsonl) under {empty}; run the sweeps first"),
])
def test_an_unusable_results_folder_is_one_line_with_status_2_and_nothing_runs(args, message, tmp_path, capsys, monkeypatch):
    from tamp_mj.experiments import __main__ as experiments

    names = {"file": str(tmp_path / "file"), "empty": str(tmp_path / "empty")}
    (tmp_path / "file").write_text("not a folder")
    (tmp_path / "empty").mkdir()
    monkeypatch.setitem(experiments.EXPERIMENTS, "square", (lambda scale: [{"x": 1}], sweep_jobs.square))
    status = experiments.main([*[a.format(**names) for a in args], "--only", "square"])
    err = capsys.readouterr().err
    assert status == 2 and err.strip() == message.format(**names)
    assert (tmp_path / "file").read_text() == "not a folder" and not any((tmp_path / "empty").iterdir())


def test_the_ray_backend_without_ray_installed_is_one_line_with_status_2(tmp_path, capsys, monkeypatch):
    from tamp_mj.experiments import __main__ as experiments

    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    monkeypatch.setitem(experiments.EXPERIMENTS, "square", (lambda scale: [{"x": 1}], sweep_jobs.square))
    status = experiments.main(["run", "--only", "square", "--backend", "ray", "--out", str(tmp_path)])
    assert status == 2 and capsys.readouterr().err.strip() == "error: --backend: ray is not installed; pip install -e '.[ray]'"
    assert read_records(tmp_path / "square_scaled.jsonl") == []


def test_a_results_file_that_cannot_be_written_mid_sweep_is_one_line_with_status_1(tmp_path, capsys, monkeypatch):
    from tamp_mj.experiments import __main__ as experiments
    from tamp_mj.experiments import sweep

    def full_disk(path, record):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(sweep, "append_record", full_disk)
    monkeypatch.setitem(experiments.EXPERIMENTS, "square", (lambda scale: [{"x": 1}], sweep_jobs.square))
    status = experiments.main(["run", "--only", "square", "--processes", "1", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert status == 1 and err.strip().splitlines()[-1] == f"error: {tmp_path / 'square_scaled.jsonl'}: No space left on device"
    assert "Traceback" not in err
