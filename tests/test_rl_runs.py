"""The RL baseline's run folders: bad input makes none, a new training forgets the old model's evaluation, Ctrl-C is one line."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tamp_mj.rl.__main__ import main
from child_output import stderr_until

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("bad, field", [("instance=99", "instance"), ("instance=abc", "instance"), ("instance=-1", "instance"),
                                        ("domain=bogus", "domain")])
@pytest.mark.parametrize("command", ["train", "evaluate"])
def test_a_bad_instance_or_domain_is_blamed_and_makes_no_folder(command, bad, field, tmp_path, capsys):
    out = tmp_path / "runs"
    assert main([command, bad, "steps=10", f"out={out}"]) == 2
    error = capsys.readouterr().err.strip()
    assert f": {field}: " in error and "model.zip" not in error and len(error.splitlines()) == 1
    assert not out.exists()


def test_without_the_rl_extra_the_error_says_to_install_a_cpu_torch_first(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails as if it were not installed
    assert main(["train", "steps=10", f"out={tmp_path / 'runs'}"]) == 2
    error = capsys.readouterr().err
    assert "CPU build of torch first" in error and "download.pytorch.org/whl/cpu" in error and ".[rl]" in error
    assert not (tmp_path / "runs").exists()


def test_a_new_training_removes_the_evaluation_of_the_model_it_replaces_and_report_shows_none(tmp_path, capsys):
    pytest.importorskip("stable_baselines3", reason="the rl extra is not installed")
    run = ["instance=0", "algo=dqn", f"out={tmp_path}"]
    folder = tmp_path / "instance0_deterministic_dqn_seed0"
    report = ["report", f"out={tmp_path}", f"png={tmp_path / 'curves.png'}"]
    assert main(["train", *run, "steps=64"]) == 0
    assert main(["evaluate", *run, "seeds=1", "worlds=symbolic", "domains=deterministic"]) == 0
    capsys.readouterr()
    assert main(report) == 0
    assert "| instance0_deterministic_dqn_seed0 | symbolic | deterministic |" in capsys.readouterr().out
    mine = folder / "notes.txt"
    mine.write_text("the user's own file")
    assert main(["train", *run, "steps=96"]) == 0
    assert not (folder / "evaluation.json").exists() and mine.read_text() == "the user's own file"
    capsys.readouterr()
    assert main(report) == 0
    assert "| symbolic |" not in capsys.readouterr().out


def test_report_does_not_show_an_evaluation_of_another_model(tmp_path, capsys):
    pytest.importorskip("stable_baselines3", reason="the rl extra is not installed")
    run = ["instance=0", "algo=dqn", f"out={tmp_path}"]
    folder = tmp_path / "instance0_deterministic_dqn_seed0"
    assert main(["train", *run, "steps=64"]) == 0
    assert main(["evaluate", *run, "seeds=1", "worlds=symbolic", "domains=deterministic"]) == 0
    evaluation = json.loads((folder / "evaluation.json").read_text())
    # As an evaluation written before a training that did not remove it (an older tamp_mj) would be.
    (folder / "evaluation.json").write_text(json.dumps({**evaluation, "model_sha256": "0" * 64}))
    capsys.readouterr()
    assert main(["report", f"out={tmp_path}", f"png={tmp_path / 'curves.png'}"]) == 0
    shown = capsys.readouterr().out
    assert "| symbolic |" not in shown and f"(not shown: {folder / 'evaluation.json'} describes no model.zip beside it" in shown


INTERRUPTIBLE = ("import runpy, signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
                 "sys.argv[0] = '{module}'; runpy.run_module('{module}', run_name='__main__', alter_sys=True)")
"""Runs a module as `python -m` would, taking Ctrl-C even where a shell that starts background jobs ignores it."""


def test_ctrl_c_during_training_prints_one_line_exits_130_and_leaves_no_folder(tmp_path):
    pytest.importorskip("stable_baselines3", reason="the rl extra is not installed")
    out = tmp_path / "runs"
    child = subprocess.Popen([sys.executable, "-c", INTERRUPTIBLE.format(module="tamp_mj.rl"), "train", "algo=dqn", "steps=1000000",
                              f"out={out}"], cwd=ROOT, stderr=subprocess.PIPE)
    seen = stderr_until(child, b"training", 120)
    assert b"training" in seen, seen.decode(errors="replace")
    child.send_signal(signal.SIGINT)
    seen += child.communicate(timeout=60)[1]
    lines = [line for line in seen.decode().replace("\r", "\n").splitlines() if line.strip() and not line.startswith("training")]
    assert child.returncode == 130 and lines == ["interrupted"]
    assert not out.exists()
