"""Programs run over batches of any number of rows, in padded chunks of a few fixed shapes.

Each distinct shape costs an XLA compile (a second or more on a 2-core CPU), so every
call is padded to BATCH rows or split into chunks of it. Most of a search's calls are
small (the booleans of one state, a few snapped moves), and a BATCH-row chunk costs a
millisecond or more where a SMALL_BATCH one costs a few tenths: a stored program also
runs calls of up to SMALL_BATCH rows at that shape, once its binary is at hand (filed by
an earlier process, or compiled after SMALL_CALLS calls it would have served) and gives
the same rows bit for bit as the BATCH one. Chunks of up to MIDDLE_BATCH rows (a
post-pass's branches, snapped samples, the rows of a sampling batch past BATCH) move to
that shape alike.
"""

from __future__ import annotations

from typing import Any, Callable

import jax
import numpy as np

from tamp_mj.planners.tamp.compiled import float64
from tamp_mj.planners.tamp.stored_program import StoredProgram

BATCH = 1024
SMALL_BATCH = 64
# About two thirds of a BATCH-row chunk's cost.
MIDDLE_BATCH = 512
# A smaller binary costs a compile of a second or so and saves a few tenths of a millisecond per call.
SMALL_CALLS = 300


class BatchedProgram:
    """`program(constants, *batched, *shared)` over the batch axis of `batched`, whatever its number of rows."""

    def __init__(self, program: Callable | StoredProgram) -> None:
        self.program = program
        # Per smaller shape, None: not decided yet; True: chunks that fit run at it; False: they never do.
        stored = isinstance(program, StoredProgram)
        self.runs_at: dict[int, bool | None] = {size: None if stored else False for size in (SMALL_BATCH, MIDDLE_BATCH)}
        self._calls = dict.fromkeys(self.runs_at, 0)

    def __call__(self, constants: Any, batched: tuple, shared: tuple = ()) -> Any:
        rows = len(jax.tree_util.tree_leaves(batched)[0])
        outputs = []
        with float64():
            begin = 0
            while begin < rows:
                size = self._size(constants, batched, shared, begin, rows)
                out = self.program(constants, *_padded(batched, begin, size, rows), *shared)
                outputs.append(jax.tree_util.tree_map(np.asarray, out))
                begin += size
        if len(outputs) == 1:
            return jax.tree_util.tree_map(lambda part: part[:rows].copy(), outputs[0])
        return jax.tree_util.tree_map(lambda *parts: np.concatenate(parts)[:rows], *outputs)

    def _size(self, constants: Any, batched: tuple, shared: tuple, begin: int, rows: int) -> int:
        """The shape of the chunk from row `begin`: the smallest that holds the rows left and runs here, else BATCH."""
        for size in self.runs_at:
            if rows - begin <= size and self._runs_at(size, constants, batched, shared, begin, rows):
                return size
        return BATCH

    def _runs_at(self, size: int, constants: Any, batched: tuple, shared: tuple, begin: int, rows: int) -> bool:
        """Whether a chunk that fits runs at `size` rows: decided once, where its binary is at hand or has paid."""
        if self.runs_at[size] is not None:
            return self.runs_at[size]
        self._calls[size] += 1
        calls = self._calls[size]
        # A filed binary is looked for at the first call only: until this process compiles one, none appears.
        if 1 < calls < SMALL_CALLS:
            return False
        small_args = (constants, *_padded(batched, begin, size, rows), *shared)
        if calls < SMALL_CALLS and not self.program.ready(*small_args):
            return False
        small = jax.tree_util.tree_leaves(self.program(*small_args))
        full = jax.tree_util.tree_leaves(self.program(constants, *_padded(batched, begin, BATCH, rows), *shared))
        left = min(size, rows - begin)
        self.runs_at[size] = all(np.array_equal(np.asarray(a)[:left], np.asarray(b)[:left], equal_nan=True)
                                 for a, b in zip(small, full))
        return self.runs_at[size]


def _padded(batched: tuple, begin: int, size: int, rows: int) -> tuple:
    """Rows begin..begin+size of every leaf, the last row repeated where fewer are left."""
    if begin + size <= rows:
        return jax.tree_util.tree_map(lambda x: x[begin:begin + size], batched)
    # One gather per leaf: the rows left, then the last one again (np.take: a third of indexing's time at 512 rows).
    index = np.minimum(np.arange(begin, begin + size), rows - 1)
    return jax.tree_util.tree_map(lambda x: np.take(x, index, axis=0), batched)
