"""The command checks every option and its output directory before it writes anything, and never mixes two runs' files."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tamp_mj import run
from tamp_mj.errors import PlanningError
from tamp_mj.output_dir import MANIFEST, STAGING_PREFIX

ROOT = Path(__file__).resolve().parent.parent


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under a folder and its content."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture
def previous_run(tmp_path) -> Path:
    """An output directory holding a previous run's files."""
    out = tmp_path / "out"
    (out / "frames").mkdir(parents=True)
    (out / "run.mp4").write_bytes(b"previous video" * 1000)
    (out / "frames" / "step_050.png").write_bytes(b"previous frame")
    (out / "report.json").write_text('{"previous": true}')
    (out / MANIFEST).write_text(json.dumps({"files": ["frames/step_050.png", "report.json", "run.mp4"], "directories": ["frames"]}))
    (out / "notes.txt").write_text("the user's own file")
    return out


@pytest.mark.parametrize("args, message", [
    (["instnce=1", "--plan", "jaxplan"], "error: instnce: not an option of the jaxplan planner; did you mean instance?"),
    (["rendr=false", "--plan", "jaxplan-paper"], "error: rendr: not an option of the jaxplan-paper planner; did you mean render?"),
    (["epochs=abc", "--plan", "jaxplan-paper"], "error: epochs: must be an integer, got 'abc'"),
    (["batch=0", "--plan", "jaxplan-guided"], "error: batch: must be at least 1, got 0"),
    (["weight=nan", "epochs=3", "--plan", "jaxplan-paper"], "error: weight: must be a finite number, got 'nan'"),
    (["init=warm", "--plan", "jaxplan-guided"], "error: init: must be one of reference, cold, got 'warm'"),
    (["colour=red"], "error: colour: not an option of the reference planner"),
    (["seed=1", "seed=2"], "error: seed: given twice ('1' and '2')"),
    (["seed=4294967296"], "error: seed: must be at most 4294967295"),
])
def test_a_bad_planner_option_is_refused_before_the_run_and_changes_no_file(previous_run, capsys, args, message):
    before = snapshot(previous_run)
    assert run.main([*args, f"out={previous_run}"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == message or (err.startswith(message) and len(err.strip().splitlines()) == 1)
    assert snapshot(previous_run) == before and not list(previous_run.glob(f"{STAGING_PREFIX}*"))


def test_planner_options_reach_the_planner_typed():
    options = run.parse_args(["--plan", "jaxplan-paper", "epochs=3", "weight=0.5", "pgpe=false", "config=jaxplan_paper"])
    assert options.planner_options == {"epochs": 3, "weight": 0.5, "pgpe": False, "config": "jaxplan_paper"}


def test_an_output_directory_that_cannot_be_made_is_refused_before_the_run(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(run, "execute", lambda *a, **k: pytest.fail("the run started"))
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert run.main(["render=false", f"out={blocker / 'out'}"]) == 2
    assert capsys.readouterr().err.startswith(f"error: out: cannot create {blocker / 'out'}")
    assert run.main(["render=false", f"out={blocker}"]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err


def test_a_failed_run_leaves_the_previous_runs_files_and_no_staging_directory(previous_run, monkeypatch):
    def fails(options, log=print):
        (options.out / "run.mp4").write_bytes(b"half a video")
        raise PlanningError("the planner gave up")

    monkeypatch.setattr(run, "execute", fails)
    before = snapshot(previous_run)
    assert run.main(["render=false", f"out={previous_run}"]) == 2
    assert snapshot(previous_run) == before and not list(previous_run.glob(f"{STAGING_PREFIX}*"))


def test_a_new_run_replaces_every_file_of_the_previous_run_and_keeps_other_files(previous_run, capsys):
    assert run.main(["instance=0", "render=false", f"out={previous_run}"]) == 0
    assert sorted(snapshot(previous_run)) == [MANIFEST, "notes.txt", "report.json"]  # no stale video or frames
    assert json.loads((previous_run / "report.json").read_text())["goal_reached"]
    assert "replaced the previous run's frames, report.json, run.mp4" in capsys.readouterr().err
    assert [p.name for p in previous_run.glob(".tamp_mj-*")] == [MANIFEST]
    assert json.loads((previous_run / MANIFEST).read_text()) == {"files": ["report.json"], "directories": []}


def test_an_output_directory_made_for_a_refused_run_is_removed_again(tmp_path):
    out, instance = tmp_path / "new" / "out", tmp_path / "empty.rddl"
    instance.write_text("")
    assert run.main([f"instance={instance}", "render=false", f"out={out}"]) == 2
    assert not (tmp_path / "new").exists()


def test_help_prints_usage_and_each_planners_options_and_exits_0():
    done = subprocess.run([sys.executable, "-m", "tamp_mj.run", "--help"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.startswith("usage: python -m tamp_mj.run") and not done.stderr
    assert "replan" in done.stdout and "exit status" in done.stdout
    options = run.help_text(["--plan", "jaxplan-paper", "--help"])
    assert "options of the jaxplan-paper planner:" in options and "weight" in options and "real > 0" in options


def test_ctrl_c_during_a_run_leaves_the_previous_runs_files(previous_run, monkeypatch, capsys):
    def interrupted(options, log=print):
        (options.out / "report.json").write_text("half")
        raise KeyboardInterrupt

    monkeypatch.setattr(run, "execute", interrupted)
    before = snapshot(previous_run)
    assert run.main(["render=false", f"out={previous_run}"]) == 130
    assert snapshot(previous_run) == before and "interrupted" in capsys.readouterr().err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_a_read_only_output_directory_is_refused_before_the_run(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(run, "execute", lambda *a, **k: pytest.fail("the run started"))
    out = tmp_path / "read_only"
    out.mkdir()
    out.chmod(0o555)
    try:
        assert run.main(["render=false", f"out={out}"]) == 2
    finally:
        out.chmod(0o755)
    assert capsys.readouterr().err.startswith(f"error: out: cannot write in {out}")


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")
def test_an_existing_directory_nobody_can_write_in_is_refused_before_the_run(capsys, monkeypatch):
    monkeypatch.setattr(run, "execute", lambda *a, **k: pytest.fail("the run started"))
    assert run.main(["render=false", "out=/proc/self"]) == 2  # not writable even for root
    assert capsys.readouterr().err.startswith("error: out: cannot write in /proc/self")


def test_a_run_leaves_the_users_own_frames_folder_that_it_does_not_write(tmp_path, capsys):
    out = tmp_path / "d"
    (out / "frames").mkdir(parents=True)
    (out / "frames" / "mine.png").write_text("x")
    assert run.main(["instance=0", "render=false", f"out={out}"]) == 0
    assert (out / "frames" / "mine.png").read_text() == "x"


@pytest.mark.parametrize("mine", ["report.json", "run.mp4", "frames/mine.png", "frames/step_000.png"])
def test_a_run_that_would_overwrite_a_file_no_run_wrote_is_refused_before_it_starts(tmp_path, capsys, monkeypatch, mine):
    monkeypatch.setattr(run, "execute", lambda *a, **k: pytest.fail("the run started"))
    out = tmp_path / "d"
    (out / mine).parent.mkdir(parents=True, exist_ok=True)
    (out / mine).write_text("the user's")
    before = snapshot(out)
    assert run.main(["instance=0", "render=true", f"out={out}"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: out: {out / mine.split('/')[0]}") and "was not written by a run" in err
    assert snapshot(out) == before


def test_a_file_the_user_puts_into_a_runs_frames_folder_is_never_deleted(previous_run, capsys):
    (previous_run / "frames" / "mine.png").write_text("x")
    assert run.main(["instance=0", "render=false", f"out={previous_run}"]) == 0
    assert sorted(snapshot(previous_run)) == [MANIFEST, "frames/mine.png", "notes.txt", "report.json"]
