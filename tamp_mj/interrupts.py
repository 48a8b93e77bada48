"""Ctrl-C that cannot be lost: a KeyboardInterrupt swallowed where Python ignores exceptions is raised again.

Python raises KeyboardInterrupt wherever the main thread happens to be. Inside a garbage-collector
callback, a finaliser or a weakref callback (JAX runs `_xla_gc_callback` at every collection, and
collections are frequent while it compiles), the exception is printed as 'Exception ignored in ...'
and dropped, and the program goes on as if nothing had happened. `catch_interrupts` keeps the
interrupt pending until the program itself has seen it: each swallowed KeyboardInterrupt is
delivered again as a new SIGINT, and `check` raises it at the points where a command decides to keep
its results.
"""

from __future__ import annotations

import _thread
import contextlib
import signal
import sys
import threading
from typing import Any, Iterator

_pending = threading.Event()
"""Set by Ctrl-C; cleared when a new guard starts."""


def _on_sigint(signum: int, frame: Any) -> None:
    _pending.set()
    raise KeyboardInterrupt


def _on_sigint_later(signum: int, frame: Any) -> None:
    _pending.set()


def _interrupt_main_again() -> None:
    if signal.getsignal(signal.SIGINT) is _on_sigint:
        _thread.interrupt_main()


def _redeliver(hook):
    """An unraisable hook that interrupts the main thread again when the exception it is shown is a swallowed Ctrl-C."""

    def unraisable(report: Any) -> None:
        if isinstance(report.exc_value, KeyboardInterrupt) and _pending.is_set():
            # From another thread, a moment later: this code still runs inside the callback that swallows exceptions.
            threading.Timer(0.01, _interrupt_main_again).start()
            return
        hook(report)

    return unraisable


@contextlib.contextmanager
def catch_interrupts() -> Iterator[None]:
    """Within this block Ctrl-C always ends in a KeyboardInterrupt that reaches the block's code (in the main thread; elsewhere a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield  # signals reach only the main thread
        return
    _pending.clear()
    previous_handler = signal.signal(signal.SIGINT, _on_sigint)
    previous_hook = sys.unraisablehook
    sys.unraisablehook = _redeliver(previous_hook)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous_handler)
        sys.unraisablehook = previous_hook
        _pending.clear()


def check() -> None:
    """Raises KeyboardInterrupt if Ctrl-C was pressed since the guard started, whether or not its exception was swallowed."""
    if _pending.is_set():
        raise KeyboardInterrupt


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Within this block Ctrl-C only sets the flag that `check` reads: for work that must not stop half-way (a commit, a clean-up)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous_handler = signal.signal(signal.SIGINT, _on_sigint_later)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous_handler)


def raise_hidden(error: BaseException) -> None:
    """Raises the KeyboardInterrupt that `error` was raised while handling, if any.

    Some libraries turn whatever their `try` catches into their own error type (pyRDDLGym's simulator
    turns a Ctrl-C during an arithmetic operation into an ArithmeticError), so the interrupt would be
    reported as a bad model or a rejected action. Call this first in any handler of such errors.
    """
    seen: set[int] = set()
    cause: BaseException | None = error
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            raise KeyboardInterrupt from error
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
