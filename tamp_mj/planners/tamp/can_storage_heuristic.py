"""A can_storage-specific heuristic, from the domain's fluents: primitive steps of the transfers still to do.

The only module of the planner that names can_storage's fluents; the planner uses it
when the model has them and `domain_heuristic` is on, and the generic RewardDistance
otherwise. For each candidate target shelf it counts the steps to deliver a held can
(retract, change shelf, extend, put down, as needed) and, per can still elsewhere, a
full transfer; the first transfer is cheaper when the arm is already at that can's
shelf. A target shelf on which the cans still to come no longer fit (`shelf_packing.fits`)
costs NO_ROOM steps more: a can must be moved out of their way first, or another
target taken. The smallest count over target shelves is h; `alternatives` gives every
shelf's count, for a search attempt that commits to one target.
"""

from __future__ import annotations

import numpy as np

from tamp_mj.geometry import Rect
from tamp_mj.planners.tamp.shelf_packing import ShelfGeometry, fits
from tamp_mj.planners.tamp.task import Task

FLUENTS = ("on-shelf", "holding", "working-shelf", "y_position_a", "x_position_c", "y_position_c")
NON_FLUENTS = ("MIN_X", "MAX_X", "MIN_Y", "MAX_Y", "SIZE_X_a", "SIZE_X_c", "SIZE_Y_c", "EPSILON")

# Steps of one full transfer from the target shelf: retract, change shelf, extend,
# move + pick up, retract, change shelf, extend, put down.
TRANSFER = 9

# What a target on which the cans to come no longer fit costs more: a transfer's steps. Moving a can out
# of their way takes fewer (move + pick up, move + put down), but at 4 the search still took such a
# target for the cheapest, filled its last free column and stalled there (tight_3x3: 13 of planner
# seeds 0-15 solved within 10 s at 4, 16 of 16 at 9).
NO_ROOM = TRANSFER

# Can positions are compared to this many decimals in the packing cache's keys.
KEY_DECIMALS = 9


class CanStorageTransfers:
    """h(states): remaining primitive steps to gather every can on the cheapest target shelf."""

    name = "can_storage"

    def __init__(self, task: Task) -> None:
        nf = task.non_fluents
        bounds = Rect(float(nf["MIN_X"]), float(nf["MIN_Y"]), float(nf["MAX_X"]), float(nf["MAX_Y"]))
        self.shelf = ShelfGeometry(bounds, float(nf["SIZE_X_a"]), float(nf["EPSILON"]))
        self.sizes = np.stack([np.asarray(nf["SIZE_X_c"], float), np.asarray(nf["SIZE_Y_c"], float)], axis=1)
        # A shelf's verdict depends only on the cans on it and where: most children of a state share it.
        self._fits: dict[bytes, bool] = {}

    @staticmethod
    def applies(task: Task) -> bool:
        """Whether the task has can_storage's fluents and non-fluents."""
        return all(name in task.state_names for name in FLUENTS) and all(name in task.non_fluents for name in NON_FLUENTS)

    def __call__(self, states) -> np.ndarray:
        """The steps to the cheapest target shelf, per state."""
        return self.alternatives(states).min(axis=1)

    def alternatives(self, states) -> np.ndarray:
        """The steps to gather every can on each shelf: (batch, shelves)."""
        on = np.asarray(states["on-shelf"], dtype=bool)            # (batch, cans, shelves)
        held = np.asarray(states["holding"], dtype=bool)            # (batch, cans)
        working = np.asarray(states["working-shelf"], dtype=bool)   # (batch, shelves)
        on_a_shelf = (np.asarray(states["y_position_a"], dtype=float) >= self.shelf.bounds.y0)[:, None]
        holding = held.any(axis=1)[:, None]
        # Every target shelf at once, a column each.
        deliver = np.where(working & on_a_shelf, 1, np.where(working, 2, on_a_shelf + 3))
        cost = np.where(holding, deliver, 0).astype(float)
        pending = ~on & ~held[:, :, None]                           # (batch, cans, shelves)
        count = pending.sum(axis=1)
        # The first can to fetch, if the arm is free: cheaper when it stands on the working shelf.
        here = (pending & (on & working[:, None, :]).any(axis=2)[:, :, None]).any(axis=1)
        first = np.where(here, np.where(on_a_shelf, 6, 7), np.where(on_a_shelf, 9, 8))
        first = np.where(holding, TRANSFER, first)
        cost += np.where(count > 0, first + TRANSFER * (count - 1), 0)
        packable = np.stack([self._packable(states, on[:, :, target]) for target in range(on.shape[2])], axis=1)
        cost += np.where(count + holding > 0, NO_ROOM * ~packable, 0)
        return cost

    def _packable(self, states, on_target: np.ndarray) -> np.ndarray:
        """Per state, whether the cans not on the target shelf (the held one first) still fit on it beside those that are."""
        xs = np.asarray(states["x_position_c"], dtype=float)
        ys = np.asarray(states["y_position_c"], dtype=float)
        held = np.asarray(states["holding"], dtype=bool)
        # How far ahead of the arm's tip a held can sits (fixed when it was picked up).
        ahead = ys - np.asarray(states["y_position_a"], dtype=float)[:, None]
        # The cache's keys, row by row of arrays rounded once for the batch.
        placed_xs = np.round(np.where(on_target, xs, 0.0), KEY_DECIMALS)
        placed_ys = np.round(np.where(on_target, ys, 0.0), KEY_DECIMALS)
        verdicts = np.ones(len(on_target), bool)
        for row, there in enumerate(on_target):
            carried = np.flatnonzero(held[row])
            key = there.tobytes() + placed_xs[row].tobytes() + placed_ys[row].tobytes() \
                + carried.tobytes() + np.round(ahead[row, carried], KEY_DECIMALS).tobytes()
            verdict = self._fits.get(key)
            if verdict is None:
                placed = np.column_stack([xs[row, there], ys[row, there], self.sizes[there]])
                coming = ~there & ~held[row]
                first = (*self.sizes[carried[0]], float(ahead[row, carried[0]])) if len(carried) else None
                verdict = self._fits[key] = fits(self.shelf, placed, self.sizes[coming], first)
            verdicts[row] = verdict
        return verdicts
