"""pyRDDLGym's RDDL parser, built under a lock: its grammar tables are a file that the first build after an install writes.

PLY writes the parser's tables (parsetab.py, in pyRDDLGym's package folder) on the first
build after an install, and every later build imports that file. Two processes building at
once, as the test workers of a fresh install do, can have one import the file while the
other is still writing it: a SyntaxError from deep inside PLY. An exclusive lock on a file
beside the tables makes the second wait for the first.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
from pathlib import Path

from pyRDDLGym.core.parser import parser as parser_module
from pyRDDLGym.core.parser.parser import RDDLParser

try:
    import fcntl
except ImportError:  # not POSIX: no lock, as before
    fcntl = None


def built_parser() -> RDDLParser:
    """A built RDDLParser; PLY's table warnings (noise for users) are swallowed."""
    parser = RDDLParser(lexer=None, verbose=False)
    with _tables_lock(), contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        parser.build()
    return parser


@contextlib.contextmanager
def _tables_lock():
    """Holds an exclusive lock for the tables' folder (in the temporary folder where that one is read-only)."""
    if fcntl is None:
        yield
        return
    folder = Path(parser_module.__file__).parent
    name = "tamp_mj-parsetab.lock"
    try:
        handle = open(folder / name, "a")
    except OSError:
        handle = open(Path(tempfile.gettempdir()) / name, "a")
    with handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
