"""Reading a child process's stderr until it shows a marker: the moment a test sends it Ctrl-C."""

from __future__ import annotations

import os
import select
import subprocess
import time


def stderr_until(child: subprocess.Popen, marker: bytes, seconds: float) -> bytes:
    """What `child` wrote to stderr until `marker` appeared, it exited, or `seconds` passed."""
    seen, deadline = b"", time.monotonic() + seconds
    while marker not in seen and time.monotonic() < deadline and child.poll() is None:
        if select.select([child.stderr], [], [], 1.0)[0]:
            seen += os.read(child.stderr.fileno(), 4096)
    return seen
