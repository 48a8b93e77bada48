"""Batch programs whose compiled binaries are kept on disk: a later process loads them without tracing the model again.

JAX's persistent cache saves the XLA compile, but every process still traces
pyRDDLGym-jax's expression tree and lowers it (a second or two per program on a 2-core
CPU) before it can look the binary up. A stored program skips both: its binary is filed
under the program's name, the argument signature and a digest of everything the traced
program depends on (the domain file, the code that builds the programs, the library
versions), and loaded as it is.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from pathlib import Path
from typing import Any, Callable

import jax
import numpy as np
from jax.experimental import serialize_executable

from tamp_mj.planners.jaxplan.cache import cache_dir

# The modules whose code is traced into the programs: a change to any of them files new binaries.
_SOURCES = ("compiled.py", "dynamics.py", "determinize.py", "stored_program.py")


def programs_dir() -> Path:
    """Where the binaries are kept: beside JAX's persistent cache, so that emptying one empties both."""
    return cache_dir() / "programs"


class StoredProgram:
    """A jitted program, compiled once per argument signature and kept on disk under `key`.

    `key` names what the traced program depends on beyond this package's code and the
    arguments' shapes (for the task's dynamics: the domain file's content and the object
    counts). The first call with a new signature loads the binary if one is filed, else
    traces, compiles and files it.
    """

    def __init__(self, name: str, function: Callable, key: tuple) -> None:
        self.name = name
        self.key = key

        def program(*args: Any) -> Any:
            return function(*args)

        # Named after the key, so that JAX's persistent cache files it under a key of its own: a
        # binary JAX read back from that cache may not serialize again (see _store), and with
        # this name JAX can hold one only where this folder lost the file it filed beside it.
        program.__name__ = program.__qualname__ = f"{name}_{_digest((key, _environment()))[:16]}"
        self.jitted = jax.jit(program)
        self._compiled: dict[tuple, Any] = {}
        self.loaded = 0
        self.compiled = 0

    def __call__(self, *args: Any) -> Any:
        signature = _signature(args)
        program = self._compiled.get(signature)
        if program is None:
            program = self._compiled[signature] = self._load_or_compile(signature, args)
        return program(*args)

    def ready(self, *args: Any) -> bool:
        """Whether a binary for the arguments' signature is at hand (compiled here, or filed and loadable), compiling none."""
        signature = _signature(args)
        if signature in self._compiled:
            return True
        loaded = _load(self._path(signature), args)
        if loaded is None:
            return False
        self.loaded += 1
        self._compiled[signature] = loaded
        return True

    def _path(self, signature: tuple) -> Path:
        digest = _digest((self.name, self.key, _printable(signature), _environment(), bool(jax.config.jax_enable_x64)))
        return programs_dir() / f"{self.name}-{digest}.bin"

    def _load_or_compile(self, signature: tuple, args: tuple) -> Any:
        path = self._path(signature)
        loaded = _load(path, args)
        if loaded is not None:
            self.loaded += 1
            return loaded
        compiled = self.jitted.lower(*args).compile()
        self.compiled += 1
        _store(path, compiled, args)
        return compiled


def _digest(value: Any) -> str:
    return hashlib.sha1(repr(value).encode()).hexdigest()


def _signature(args: tuple) -> tuple:
    """The arguments' tree structure and each leaf's shape and dtype: what a compiled binary is specific to.

    Computed at every call, so kept to hashable objects (the tree, dtypes), not their names: the
    names took a tenth of the planner's time. `_printable` names them for a file's digest."""
    leaves, tree = jax.tree_util.tree_flatten(args)
    return (tree,) + tuple((np.shape(leaf), leaf.dtype if hasattr(leaf, "dtype") else np.result_type(leaf)) for leaf in leaves)


def _printable(signature: tuple) -> tuple:
    """A signature in names only, the same in every process."""
    tree, *leaves = signature
    return (str(tree),) + tuple((shape, str(dtype)) for shape, dtype in leaves)


def _load(path: Path, args: tuple) -> Any | None:
    """The binary filed at `path`, checked by one run on `args`; None (and the file removed) where it does not load or run."""
    try:
        blob = path.read_bytes()
    except OSError:
        return None
    try:
        program = serialize_executable.deserialize_and_load(*pickle.loads(blob))
        jax.block_until_ready(program(*args))
        return program
    except Exception:  # a truncated or foreign file, or a binary this jaxlib cannot run: compile afresh
        path.unlink(missing_ok=True)
        return None


def _store(path: Path, compiled: Any, args: tuple) -> None:
    """Files `compiled` at `path` if its binary, loaded back, gives bit for bit the same outputs on `args`.

    A binary that JAX itself read from its persistent cache does not always serialize
    into one that runs (XLA's CPU backend may drop its functions): such a program is
    simply not filed, and the next process traces it again.
    """
    try:
        blob = pickle.dumps(serialize_executable.serialize(compiled))
        again = serialize_executable.deserialize_and_load(*pickle.loads(blob))
        expected, got = compiled(*args), again(*args)
        same = all(np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)
                   for a, b in zip(jax.tree_util.tree_leaves(expected), jax.tree_util.tree_leaves(got)))
    except Exception:  # serialization unsupported here: the program still runs, unfiled
        return
    if not same:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    # Written aside and renamed: a process reading the folder meanwhile never sees half a file.
    with tempfile.NamedTemporaryFile(dir=path.parent, delete=False, suffix=".part") as part:
        part.write(blob)
    os.replace(part.name, path)


_environment_digest: tuple | None = None


def _environment() -> tuple:
    """The code and libraries every binary depends on: this package's program modules, jax, pyRDDLGym(-jax), the device."""
    global _environment_digest
    if _environment_digest is None:
        from importlib.metadata import version

        folder = Path(__file__).resolve().parent
        code = hashlib.sha1(b"".join((folder / name).read_bytes() for name in _SOURCES)).hexdigest()
        device = jax.devices()[0]
        _environment_digest = (code, jax.__version__, version("jaxlib"), version("pyRDDLGym"), version("pyRDDLGym-jax"),
                               device.platform, device.device_kind)
    return _environment_digest
