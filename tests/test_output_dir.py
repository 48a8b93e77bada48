"""A run replaces only what runs wrote: whatever the user keeps in the output directory survives every run, or the run is refused."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tamp_mj.errors import UsageError
from tamp_mj.output_dir import MANIFEST, OutputDir

RUN_FILES = ("report.json", "run.mp4", "frames/step_000.png", "frames/step_001.png")
USER_FILES = (*RUN_FILES, "notes.txt", "frames/mine.png", "frames/sub/deep.png", "run.mp4.bak")


def files(folder: Path) -> dict[str, str]:
    return {p.relative_to(folder).as_posix(): p.read_text() for p in folder.rglob("*") if p.is_file() and p.name != MANIFEST}


def one_run(out: Path, writes: list[str], tag: str) -> dict[str, str] | None:
    """A run writing `writes`; what it wrote, or None if it was refused."""
    try:
        output = OutputDir.prepare(out, tuple(sorted({w.split("/")[0] for w in writes})) or ("report.json",))
    except UsageError:
        return None
    for name in writes:
        (output.staging / name).parent.mkdir(parents=True, exist_ok=True)
        (output.staging / name).write_text(tag)
    try:
        output.commit()
    except FileExistsError:
        output.discard()
        return None
    return {name: tag for name in writes}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    user=st.lists(st.sampled_from(USER_FILES), unique=True, max_size=4),
    runs=st.lists(st.lists(st.sampled_from(RUN_FILES), unique=True, max_size=4), min_size=1, max_size=4),
)
def test_no_run_deletes_or_changes_a_file_it_did_not_write(tmp_path_factory, user, runs):
    out = tmp_path_factory.mktemp("out")
    for name in user:
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_text("the user's")
    last: dict[str, str] = {}
    for i, writes in enumerate(runs):
        before = files(out)
        wrote = one_run(out, writes, f"run {i}")
        if wrote is None:
            assert files(out) == before  # refused: nothing changed
            continue
        # The user's files all stay; of the runs' files, only this run's are left.
        assert files(out) == {**{n: c for n, c in before.items() if n not in last}, **wrote}
        last = wrote
    assert all(files(out).get(name) == "the user's" for name in user if name not in last)


def test_a_run_into_a_folder_whose_manifest_is_unreadable_trusts_nothing_in_it(tmp_path):
    (tmp_path / "report.json").write_text("the user's")
    (tmp_path / MANIFEST).write_text("not json")
    with pytest.raises(UsageError, match="was not written by a run"):
        OutputDir.prepare(tmp_path, ("report.json",))
