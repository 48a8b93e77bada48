"""Whether a process still runs: files named after a process are abandoned only once it has gone."""

from __future__ import annotations

import os


def is_running(pid: int) -> bool:
    """Whether process `pid` exists (one of another user's counts: it may still own its files)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
