"""A run's folder, made for a training and taken away again if the training saves nothing."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path

from tamp_mj.errors import UsageError


@contextlib.contextmanager
def run_folder(folder: Path) -> Iterator[Path]:
    """Makes `folder` (and its missing parents); removes those it made if the body raises, Ctrl-C included."""
    created = [p for p in (folder, *folder.parents) if not p.exists()]
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise UsageError("out", f"cannot create {folder}: {error.strerror or error}") from None
    try:
        yield folder
    except BaseException:
        for made in created:  # innermost first; a folder that holds anything stays
            with contextlib.suppress(OSError):
                made.rmdir()
        raise
