"""Ctrl-C during a sweep: a KeyboardInterrupt that reaches the sweep even when it lands inside a garbage-collector callback.

JAX registers a gc callback (`_xla_gc_callback`); Python ignores an exception raised in one, so a
Ctrl-C handled while it runs is printed as "Exception ignored" and lost, and the sweep goes on.
"""

from __future__ import annotations

import contextlib
import gc
import os
import signal
import threading
from types import FrameType
from typing import Iterator

RETRY_SECONDS = 0.05
"""How soon a Ctrl-C that landed in a gc callback is delivered again: after the collection has ended."""


def _in_gc_callback(frame: FrameType | None) -> bool:
    """Whether `frame` or a frame it was called from is a gc callback's."""
    codes = {callback.__code__ for callback in gc.callbacks if hasattr(callback, "__code__")}
    while frame is not None:
        if frame.f_code in codes:
            return True
        frame = frame.f_back
    return False


def _interrupt(signum: int, frame: FrameType | None) -> None:
    """KeyboardInterrupt, or, inside a gc callback where it would be swallowed, the same signal again a moment later."""
    if _in_gc_callback(frame):
        threading.Timer(RETRY_SECONDS, os.kill, (os.getpid(), signum)).start()
        return
    raise KeyboardInterrupt


@contextlib.contextmanager
def delivered_interrupts() -> Iterator[None]:
    """Within the block, Ctrl-C raises KeyboardInterrupt outside gc callbacks (main thread only; elsewhere nothing changes)."""
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        yield
        return
    previous = signal.signal(signal.SIGINT, _interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
