"""Generated instances are valid, varied and reproducible from their seed."""

from __future__ import annotations

import errno
import hashlib
import io
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tamp_mj import InstanceError, generator, load_problem
from tamp_mj.generator import MAX_CANS, MAX_SHELVES, SPACE, GeneratorSpec, generate_instance, instance_text, main
from tamp_mj.arms.limits import check_instance
from tamp_mj.geometry import Rect


def test_the_same_seed_gives_the_same_instance():
    spec = GeneratorSpec(n_shelves=3, n_cans=5)
    assert instance_text(7, spec) == instance_text(7, spec)
    assert instance_text(7, spec) != instance_text(8, spec)


@pytest.mark.parametrize("seed", range(10))
def test_generated_cans_keep_apart_and_use_several_shelves(tmp_path, seed):
    problem = load_problem(generate_instance(seed, tmp_path / "g.rddl", GeneratorSpec(n_shelves=3, n_cans=6)))
    state = problem.initial
    assert len({c.shelf for c in state.cans.values()}) >= 2
    rects = {c: problem.can_rect(c, state) for c in problem.cans}
    for a in problem.cans:
        grown = Rect(rects[a].x0 - 0.49, rects[a].y0 - 0.49, rects[a].x1 + 0.49, rects[a].y1 + 0.49)
        for b in problem.cans:
            if a != b and state.cans[a].shelf == state.cans[b].shelf:
                assert not grown.overlaps(rects[b])


def test_a_request_too_crowded_for_the_shelves_is_an_instance_error(tmp_path):
    with pytest.raises(InstanceError, match="cannot place"):
        generate_instance(0, tmp_path / "g.rddl", GeneratorSpec(n_shelves=2, n_cans=80, shelf_size=5.0))


def test_a_single_shelf_is_refused_since_it_starts_at_the_goal(tmp_path):
    with pytest.raises(InstanceError, match="at least two shelves"):
        generate_instance(0, tmp_path / "g.rddl", GeneratorSpec(n_shelves=1, n_cans=3))


def test_the_generator_command_writes_a_loadable_instance(tmp_path, capsys):
    out = tmp_path / "cli.rddl"
    assert main(["--seed", "3", "--shelves", "4", "--cans", "2", "--can-size", "1.2", "1.3", "--out", str(out)]) == 0
    problem = load_problem(out)
    assert len(problem.shelves) == 4
    assert all(1.2 <= size <= 1.3 for sizes in problem.can_sizes.values() for size in sizes)


def test_the_generator_command_reports_an_impossible_request(tmp_path, capsys):
    assert main(["--shelves", "2", "--cans", "80", "--shelf-size", "4", "--out", str(tmp_path / "x.rddl")]) == 2
    assert "cannot place 80 cans" in capsys.readouterr().err


# SHA-256 of instance_text for seeds 0..19, recorded before the placement options existed.
UNCHANGED_OUTPUT = {
    GeneratorSpec(): "fd510e8ec317d12f772eb89a9a783d6e97b4b645c914d5c566786bbadb2a8e4c",
    GeneratorSpec(n_shelves=3, n_cans=5): "eba1ff5c504134604113d71f170467eb78074c416395295fc2b76a94be2c2e51",
    GeneratorSpec(n_shelves=4, n_cans=8, shelf_size=12.0, can_size=(1.0, 2.0)): "dda0158f8adefd13b6c4f59818e612224c0902081c3e4bd39ae4d509e0149f74",
}


@pytest.mark.parametrize("spec", list(UNCHANGED_OUTPUT), ids=["default", "3x5", "4x8 on 12"])
def test_without_the_new_options_the_output_is_byte_for_byte_what_it_was(spec):
    text = "".join(instance_text(seed, spec) for seed in range(20))
    assert hashlib.sha256(text.encode()).hexdigest() == UNCHANGED_OUTPUT[spec]


def drawn(tmp_path, spec, seeds=range(8)):
    for seed in seeds:
        yield load_problem(generate_instance(seed, tmp_path / f"g{seed}.rddl", spec))


def test_edges_put_every_can_on_its_shelfs_edges_and_so_into_its_corners(tmp_path):
    for problem in drawn(tmp_path, GeneratorSpec(n_shelves=2, n_cans=4, edges=1.0)):
        for can, place in problem.initial.cans.items():
            size_x, size_y = problem.can_sizes[can]
            assert place.x == pytest.approx(0.0) or place.x + size_x == pytest.approx(10.0)
            assert place.y == pytest.approx(0.0) or place.y + size_y == pytest.approx(10.0)


def touches(a: Rect, b: Rect) -> bool:
    """Edge to edge: the footprints share a boundary segment or corner and do not overlap."""
    close = lambda u, v: abs(u - v) < 1e-6  # noqa: E731
    side = (close(a.x1, b.x0) or close(b.x1, a.x0)) and a.y0 <= b.y1 + 1e-6 and b.y0 <= a.y1 + 1e-6
    front = (close(a.y1, b.y0) or close(b.y1, a.y0)) and a.x0 <= b.x1 + 1e-6 and b.x0 <= a.x1 + 1e-6
    return side or front


def test_touching_places_every_later_can_of_a_shelf_edge_to_edge_against_an_earlier_one(tmp_path):
    touching = 0
    for problem in drawn(tmp_path, GeneratorSpec(n_shelves=2, n_cans=6, clearance=0.0, touching=1.0)):
        state = problem.initial
        for i, can in enumerate(problem.cans):
            earlier = [c for c in problem.cans[:i] if state.cans[c].shelf == state.cans[can].shelf]
            if earlier:
                assert any(touches(problem.can_rect(can, state), problem.can_rect(c, state)) for c in earlier), can
                touching += 1
    assert touching >= 20


def test_shelf_sides_arm_width_and_can_depth_are_options(tmp_path):
    spec = GeneratorSpec(shelf_size=(20.0, 5.0), arm_width=0.5, can_size=(0.6, 0.9), can_depth=(1.5, 2.0))
    for problem in drawn(tmp_path, spec, seeds=range(3)):
        assert (problem.bounds.x1, problem.bounds.y1, problem.arm_width) == (20.0, 5.0, 0.5)
        for size_x, size_y in problem.can_sizes.values():
            assert 0.6 <= size_x <= 0.9 and 1.5 <= size_y <= 2.0


def test_cans_narrower_than_the_arm_stand_where_the_arm_can_centre_on_them(tmp_path):
    for problem in drawn(tmp_path, GeneratorSpec(n_cans=6, arm_width=2.0, can_size=(0.5, 0.8), edges=0.7)):
        for can, place in problem.initial.cans.items():
            assert place.x + problem.can_sizes[can][0] >= 1.0 - 1e-9 and place.x <= 9.0 + 1e-9


@pytest.mark.parametrize("spec, field", [
    (GeneratorSpec(shelf_size=0.0), "shelf_size"),
    (GeneratorSpec(shelf_size=(10.0, float("nan"))), "shelf_size"),
    (GeneratorSpec(can_size=(1.5, 1.0)), "can_size"),
    (GeneratorSpec(can_depth=(2.0, float("inf"))), "can_depth"),
    (GeneratorSpec(arm_width=12.0), "arm_width"),
    (GeneratorSpec(can_size=(1.0, 11.0)), "can_size"),
    (GeneratorSpec(clearance=-1.0), "clearance"),
    (GeneratorSpec(edges=1.5), "edges"),
    (GeneratorSpec(touching=0.5), "touching"),
    (GeneratorSpec(n_cans=1), "n_cans"),
    (GeneratorSpec(can_size=(4.0, 4.5)), "can_size"),
    (GeneratorSpec(can_size=(1.0, 3.999)), "can_size"),  # drawn in hundredths: up to 4.00 deep
    (GeneratorSpec(can_size=(0.5, 1.0), can_depth=(3.0, 4.5)), "can_depth"),
    (GeneratorSpec(shelf_size=(10.0, 3.0), can_size=(0.5, 1.0), can_depth=(2.0, 3.5)), "can_depth"),
])
def test_an_impossible_spec_is_an_instance_error_naming_the_field(spec, field, tmp_path):
    with pytest.raises(InstanceError) as refused:
        generate_instance(0, tmp_path / "g.rddl", spec)
    assert refused.value.field == field
    assert not (tmp_path / "g.rddl").exists()


@pytest.mark.parametrize("args, field", [
    (["--seed", "-1"], "seed"),
    (["--seed", "abc"], "seed"),
    (["--can-size", "1.5", "1.0"], "can_size"),
    (["--shelf-size", "0"], "shelf_size"),
    (["--shelf-size", "-10"], "shelf_size"),
    (["--shelf-size", "nan"], "shelf_size"),
    (["--shelf-size", "inf"], "shelf_size"),
    (["--shelf-size", "10", "5", "3"], "shelf_size"),
    (["--edges", "2"], "edges"),
    (["--cans", "1"], "cans"),
    (["--shelves", "1"], "shelves"),
    (["--can-size", "4", "4.5", "--cans", "2"], "can_size"),
    (["--can-depth", "4", "4.5"], "can_depth"),
])
def test_the_generator_command_answers_a_bad_option_in_one_line_naming_it(args, field, tmp_path, capsys):
    out = tmp_path / "g.rddl"
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {field}: ") and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_the_generator_command_answers_an_out_path_it_cannot_write_in_one_line(tmp_path, capsys, monkeypatch):
    cases = [tmp_path / "missing" / "g.rddl", tmp_path]
    for out in cases:
        assert main(["--out", str(out)]) == 2
    refuse = lambda self, text: (_ for _ in ()).throw(PermissionError(13, "Permission denied"))  # noqa: E731
    monkeypatch.setattr(Path, "write_text", refuse)
    assert main(["--out", str(tmp_path / "locked.rddl")]) == 2
    errors = capsys.readouterr().err.strip().splitlines()
    assert len(errors) == 3 and all(e.startswith("error: out: ") for e in errors), errors
    assert "No such file or directory" in errors[0] and "is a directory" in errors[1] and "Permission denied" in errors[2]


def test_the_generator_module_prints_no_traceback_for_a_negative_seed(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "tamp_mj.generator", "--seed", "-1", "--out", str(tmp_path / "g.rddl")],
        cwd=Path(__file__).resolve().parent.parent, capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 2 and done.stderr.strip() == "error: seed: must be a non-negative integer, got -1"


def test_an_instance_that_does_not_load_is_not_written_and_leaves_the_old_file_as_it_was(tmp_path, monkeypatch):
    out = tmp_path / "g.rddl"
    out.write_text("the old file")
    broken = instance_text(0, GeneratorSpec()).replace("EPSILON = 1.0", "EPSILON = -1.0")
    monkeypatch.setattr("tamp_mj.generator.instance_text", lambda seed, spec, progress=None: broken)
    with pytest.raises(InstanceError) as refused:
        generate_instance(0, out)
    assert (refused.value.path, refused.value.field) == (out, "EPSILON")
    assert [p.name for p in tmp_path.iterdir()] == ["g.rddl"] and out.read_text() == "the old file"


def test_every_can_of_the_legal_space_is_placed_in_hundredths():
    # "arm 2" seeds 15 and 17 once wrote a can's x at the arm's reach unrounded (0.31000000000000005).
    for region, spec in SPACE.items():
        for seed in range(20):
            text = instance_text(seed, spec)
            for value in re.findall(r"_position_c\(c\d+\) = ([^;]+);", text):
                assert float(value) == round(float(value), 2), (region, seed, value)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(low=st.floats(0.01, 1.5), extra=st.floats(0.0, 1.0), depth=st.booleans())
def test_the_generator_writes_only_instances_the_physical_mirror_builds_or_refuses_naming_the_option(tmp_path, capsys, low, extra, depth):
    sizes = [f"{low:.3f}", f"{low + extra:.3f}"]
    args = ["--can-size", "1", "1.5", "--can-depth", *sizes] if depth else ["--can-size", *sizes]
    out = tmp_path / "g.rddl"
    out.unlink(missing_ok=True)
    capsys.readouterr()
    status = main([*args, "--shelf-size", "12", "--out", str(out)])
    if status == 0:
        check_instance(load_problem(out), "gantry")
    else:
        assert status == 2 and not out.exists()
        assert capsys.readouterr().err.startswith(("error: can_size: ", "error: can_depth: ", "error: cans: cannot place"))


@pytest.mark.parametrize("args, field", [
    (["--can-size", "0.3", "0.4"], "can_size"),
    (["--can-depth", "0.2", "1.0"], "can_depth"),
])
def test_cans_thinner_than_physics_builds_are_refused_naming_the_option(tmp_path, capsys, args, field):
    assert main([*args, "--out", str(tmp_path / "g.rddl")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {field}: MIN (") and "below 0.44 units" in err and not (tmp_path / "g.rddl").exists()


@pytest.mark.parametrize("args, message", [
    (["--shelves", "10000"], f"error: shelves: at most {MAX_SHELVES} (loading grows with the square of the shelves), got 10000"),
    (["--cans", "1000000", "--shelf-size", "100000"], f"error: cans: at most {MAX_CANS} (placing grows with the square of the cans), got 1000000"),
])
def test_requests_beyond_the_stated_limits_are_refused_at_once(tmp_path, capsys, args, message):
    started = time.monotonic()
    assert main([*args, "--out", str(tmp_path / "g.rddl")]) == 2
    assert capsys.readouterr().err.strip() == message and time.monotonic() - started < 5


def test_the_largest_request_allowed_finishes_and_reports_progress_on_long_work(tmp_path, monkeypatch):
    monkeypatch.setattr(generator, "PROGRESS_SECONDS", 0.0)
    stream = io.StringIO()
    out = generate_instance(0, tmp_path / "g.rddl", GeneratorSpec(n_shelves=MAX_SHELVES, n_cans=MAX_CANS, shelf_size=100.0),
                            generator.Progress(stream))
    assert len(load_problem(out).cans) == MAX_CANS
    lines = stream.getvalue().splitlines()
    assert lines[0] == f"placed 0 of {MAX_CANS} cans ..." and lines[-1] == "loading g.rddl to check it ..."


def drafts(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_ctrl_c_prints_one_line_exits_130_and_leaves_no_draft_and_the_old_file(tmp_path, capsys, monkeypatch):
    out = tmp_path / "g.rddl"
    out.write_text("the old file")
    monkeypatch.setattr(generator, "load_problem", lambda path: (_ for _ in ()).throw(KeyboardInterrupt()))
    assert main(["--out", str(out)]) == 130
    assert capsys.readouterr().err == "interrupted; nothing written\n"
    assert drafts(tmp_path) == [] and out.read_text() == "the old file"


def test_a_terminated_generator_removes_its_draft(tmp_path, monkeypatch):
    monkeypatch.setattr(generator, "load_problem", lambda path: signal.raise_signal(signal.SIGTERM))
    previous = signal.signal(signal.SIGTERM, generator._terminated)
    try:
        with pytest.raises(SystemExit) as exited:
            main(["--out", str(tmp_path / "g.rddl")])
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert exited.value.code == 128 + signal.SIGTERM and drafts(tmp_path) == []


def test_a_draft_left_by_a_killed_generator_is_removed_by_the_next_run(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    left = tmp_path / f".g.rddl.{dead.pid}-0badf00d.rddl"
    left.write_text("a draft of 8.9 MB")
    mine = tmp_path / f".g.rddl.{os.getpid()}-0badf00d.rddl"  # a running process's draft stays
    mine.write_text("in progress")
    generate_instance(0, tmp_path / "g.rddl")
    assert drafts(tmp_path) == [mine.name]


def test_a_read_only_file_system_gives_one_line_naming_out_not_the_cleanups_error(tmp_path, capsys, monkeypatch):
    def read_only(*args, **kwargs):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(Path, "write_text", read_only)
    monkeypatch.setattr(Path, "unlink", read_only)
    out = tmp_path / "g.rddl"
    assert main(["--out", str(out)]) == 2
    assert capsys.readouterr().err == f"error: out: cannot write {out}: Read-only file system\n"
