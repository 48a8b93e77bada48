"""Programs run over batches of any number of rows, in padded chunks of a few fixed shapes.

Each distinct shape costs an XLA compile (a second or more on a 2-core CPU), so every
call is padded to BATCH rows or split into chunks of it. Most of a search's calls are
small (the booleans of one state, a few snapped moves), and a BATCH-row chunk costs a
millisecond or more where a SMALL_BATCH one costs a few tenths: a stored program also
runs calls of up to SMALL_BATCH rows at that shape, once its binary is at hand (filed by
an earlier process, or compiled after SMALL_CALLS calls it would have served) and gives
the same rows bit for bit as the BATCH one.
"""

from __future__ import annotations

from typing import Any, Callable

import jax
import numpy as np

from tamp_mj.planners.tamp.compiled import float64
from tamp_mj.planners.tamp.stored_program import StoredProgram

BATCH = 1024
SMALL_BATCH = 64
# A small binary costs a compile of a second or so and saves about a millisecond per call.
SMALL_CALLS = 300


class BatchedProgram:
    """`program(constants, *batched, *shared)` over the batch axis of `batched`, whatever its number of rows."""

    def __init__(self, program: Callable | StoredProgram) -> None:
        self.program = program
        # None: not decided yet; True: small calls run at SMALL_BATCH rows; False: they never do.
        self.small: bool | None = None if isinstance(program, StoredProgram) else False
        self._small_calls = 0

    def __call__(self, constants: Any, batched: tuple, shared: tuple = ()) -> Any:
        rows = len(jax.tree_util.tree_leaves(batched)[0])
        outputs = []
        with float64():
            size = SMALL_BATCH if rows <= SMALL_BATCH and self._runs_small(constants, batched, shared, rows) else BATCH
            for begin in range(0, rows, size):
                out = self.program(constants, *_padded(batched, begin, size), *shared)
                outputs.append(jax.tree_util.tree_map(np.asarray, out))
        return jax.tree_util.tree_map(lambda *parts: np.concatenate(parts)[:rows], *outputs)

    def _runs_small(self, constants: Any, batched: tuple, shared: tuple, rows: int) -> bool:
        """Whether this call runs at SMALL_BATCH rows: decided once, where the small binary is at hand or has paid."""
        if self.small is not None:
            return self.small
        self._small_calls += 1
        # A filed binary is looked for at the first small call only: until this process compiles one, none appears.
        if 1 < self._small_calls < SMALL_CALLS:
            return False
        small_args = (constants, *_padded(batched, 0, SMALL_BATCH), *shared)
        if self._small_calls < SMALL_CALLS and not self.program.ready(*small_args):
            return False
        small = jax.tree_util.tree_leaves(self.program(*small_args))
        full = jax.tree_util.tree_leaves(self.program(constants, *_padded(batched, 0, BATCH), *shared))
        self.small = all(np.array_equal(np.asarray(a)[:rows], np.asarray(b)[:rows], equal_nan=True)
                         for a, b in zip(small, full))
        return self.small


def _padded(batched: tuple, begin: int, size: int) -> tuple:
    """Rows begin..begin+size of every leaf, the last row repeated where fewer are left."""
    def cut(x):
        part = x[begin:begin + size]
        if len(part) < size:
            part = np.concatenate([part, np.repeat(part[-1:], size - len(part), axis=0)])
        return part
    return jax.tree_util.tree_map(cut, batched)
