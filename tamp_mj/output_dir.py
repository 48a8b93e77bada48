"""A run's output directory as a unit: checked before the run, written in a fresh staging directory
inside it, and swapped in whole when the run is done, so two runs' files never mix.

A run records what it wrote in a manifest (MANIFEST). The next run replaces only what the manifest
lists, and refuses to start where it would have to overwrite anything else: a run never deletes a
file it did not write."""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from tamp_mj.errors import UsageError
from tamp_mj.processes import is_running

ARTIFACTS = ("report.json", "run.mp4", "frames")
"""What a run may write, at the top of the output directory."""

MANIFEST = ".tamp_mj-run.json"
"""The record of what the last run wrote: {"files": [...], "directories": [...]}, paths relative to the output directory."""

STAGING_PREFIX = ".tamp_mj-staging-"
RETIRED_PREFIX = ".tamp_mj-previous-"


class OutputDir:
    """An output directory that a run writes into through `staging` and that `commit` replaces as a whole."""

    def __init__(self, path: Path, staging: Path, created: list[Path]) -> None:
        self.path = path
        self.staging = staging
        self._created = created

    @classmethod
    def prepare(cls, path: Path, writes: tuple[str, ...] = ARTIFACTS) -> "OutputDir":
        """Checks that `path` is, or can become, a writable directory in which each of `writes` is absent
        or the previous run's, and makes a staging directory in it; UsageError('out', reason) otherwise.
        Nothing else in `path` changes until `commit`."""
        if not str(path).strip():
            raise UsageError("out", "must name a directory")
        if path.exists() and not path.is_dir():
            raise UsageError("out", f"{path} exists and is not a directory")
        if path.is_dir():
            foreign = _foreign(path, writes, _read_manifest(path))
            if foreign is not None:
                raise UsageError("out", f"{foreign} was not written by a run ({MANIFEST} does not list it); move it or choose another out=")
        missing = [p for p in (path, *path.parents) if not p.exists()]
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            _remove_created(missing)
            raise UsageError("out", f"cannot create {path}: {error.strerror or error}") from None
        try:
            staging = Path(tempfile.mkdtemp(prefix=f"{STAGING_PREFIX}{os.getpid()}-", dir=path))
        except OSError as error:
            _remove_created(missing)
            raise UsageError("out", f"cannot write in {path}: {error.strerror or error}") from None
        return cls(path, staging, missing)

    def commit(self) -> list[str]:
        """Replaces the previous run's files by this run's and records them; returns the names replaced or removed.

        FileExistsError, with nothing changed, if this run wrote a name that holds a file no run wrote."""
        previous = _read_manifest(self.path)
        staged = sorted(entry.name for entry in self.staging.iterdir())
        foreign = _foreign(self.path, tuple(staged), previous)
        if foreign is not None:
            raise FileExistsError(errno.EEXIST, f"was not written by a run ({MANIFEST} does not list it)", str(foreign))
        manifest = _manifest_of(self.staging)
        retired = Path(tempfile.mkdtemp(prefix=f"{RETIRED_PREFIX}{os.getpid()}-", dir=self.path))
        # The old files move aside first: a crash half-way leaves them in `retired`, not lost.
        replaced = sorted({Path(name).parts[0] for name in previous["files"] if _exists(self.path / name)})
        for name in previous["files"]:
            if _exists(self.path / name):
                (retired / name).parent.mkdir(parents=True, exist_ok=True)
                (self.path / name).rename(retired / name)
        for name in sorted(previous["directories"], key=lambda d: -len(Path(d).parts)):
            with contextlib.suppress(OSError):  # still holding files no run wrote: they stay
                (self.path / name).rmdir()
        for name in staged:
            (self.staging / name).rename(self.path / name)
        self.staging.rmdir()
        write_json(self.path / f"{MANIFEST}.{os.getpid()}", manifest)
        os.replace(self.path / f"{MANIFEST}.{os.getpid()}", self.path / MANIFEST)
        shutil.rmtree(retired, ignore_errors=True)
        _remove_abandoned(self.path)
        return replaced

    def discard(self) -> None:
        """Removes the staging directory, and the directories `prepare` created, leaving `path` as it was."""
        shutil.rmtree(self.staging, ignore_errors=True)
        _remove_created(self._created)


def _read_manifest(path: Path) -> dict[str, list[str]]:
    """What the last run into `path` wrote; nothing if no run recorded it (or its record is unreadable)."""
    try:
        data = json.loads((path / MANIFEST).read_text(encoding="utf-8"))
        return {key: [str(name) for name in data[key]] for key in ("files", "directories")}
    except (OSError, ValueError, TypeError, KeyError):
        return {"files": [], "directories": []}


def _manifest_of(folder: Path) -> dict[str, list[str]]:
    """Every file and directory under `folder`, relative to it."""
    entries = sorted(folder.rglob("*"))
    return {
        "files": [p.relative_to(folder).as_posix() for p in entries if not p.is_dir() or p.is_symlink()],
        "directories": [p.relative_to(folder).as_posix() for p in entries if p.is_dir() and not p.is_symlink()],
    }


def _foreign(path: Path, names: tuple[str, ...], manifest: dict[str, list[str]]) -> Path | None:
    """The first thing under `path`/name, for each of `names`, that the run `manifest` records did not write."""
    files, directories = set(manifest["files"]), set(manifest["directories"])
    for name in names:
        top = path / name
        if not _exists(top):
            continue
        for entry in [top, *(sorted(top.rglob("*")) if top.is_dir() and not top.is_symlink() else [])]:
            relative = entry.relative_to(path).as_posix()
            if relative not in (directories if entry.is_dir() and not entry.is_symlink() else files):
                return entry
    return None


def write_json(path: Path, data: Any) -> None:
    """Writes `data` as strict JSON: NumPy values as Python ones, NaN and infinities as null (JSON has neither)."""
    path.write_text(json.dumps(_strict(data), indent=2, allow_nan=False) + "\n", encoding="utf-8")


def _strict(value: Any) -> Any:
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _strict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_strict(v) for v in value]
    if value is None or isinstance(value, (bool, int, str)):
        return value
    return str(value)


def _exists(path: Path) -> bool:
    return path.exists() or path.is_symlink()


def _remove_created(created: list[Path]) -> None:
    """Removes directories made for a run that never committed, deepest first, if they are still empty."""
    for directory in created:
        try:
            directory.rmdir()
        except OSError:
            return


def _remove_abandoned(path: Path) -> None:
    """Removes what runs killed before they committed left behind, once a later run has committed."""
    for entry in [*path.glob(f"{STAGING_PREFIX}*"), *path.glob(f"{RETIRED_PREFIX}*")]:
        pid = entry.name.split("-")[2]
        if pid.isdigit() and not is_running(int(pid)):
            shutil.rmtree(entry, ignore_errors=True)


    return True
