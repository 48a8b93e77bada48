"""Run functions for sweep tests, in a module of their own so that spawned worker processes can import them."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path


def square(spec):
    """A run that returns quickly."""
    return {"square": spec["x"] ** 2}


def dies_once(spec):
    """A run that kills its own process (as the out-of-memory killer would) the first time it sees x = 2."""
    marker = Path(spec["marker"])
    if spec["x"] == 2 and not marker.exists():
        marker.write_text("died")
        os.kill(os.getpid(), signal.SIGKILL)
    return {"square": spec["x"] ** 2}


def slow(spec):
    """A run that takes a while, so that a sweep can be interrupted in the middle."""
    time.sleep(0.3)
    return {"x": spec["x"]}


def slow_specs(scale):
    """Thirty slow runs."""
    return [{"x": i} for i in range(30)]
