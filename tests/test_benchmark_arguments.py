"""The benchmark scripts refuse edge values of their arguments with one clear line, before measuring anything."""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"


@pytest.mark.parametrize("script, args, message", [
    ("rddl_layer.py", ["--runs", "0"], "error: --runs: must be at least 1, got 0"),
    ("rddl_layer.py", ["--runs", "-3"], "error: --runs: must be at least 1, got -3"),
    ("physics_throughput.py", ["--runs", "0"], "error: --runs: must be at least 1, got 0"),
    ("physics_throughput.py", ["--render-runs", "0"], "error: --render-runs: must be at least 1, got 0"),
    ("physics_throughput.py", ["--instance", "9"], "error: --instance: 9: instance: unknown instance number"),
    ("physics_throughput.py", ["--instance", "missing.rddl"], "error: --instance: missing.rddl: instance: no such file"),
])
def test_an_edge_value_is_refused_in_one_line_with_status_2(monkeypatch, capsys, script, args, message):
    monkeypatch.setattr(sys, "argv", [script, *args])
    with pytest.raises(SystemExit) as exited:
        runpy.run_path(str(BENCHMARKS / script), run_name="__main__")
    captured = capsys.readouterr()
    assert exited.value.code == 2 and not captured.out
    assert captured.err.strip().splitlines()[-1].startswith(f"{script}: {message}")
