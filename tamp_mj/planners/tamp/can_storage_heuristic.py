"""A can_storage-specific heuristic, from the domain's fluents: primitive steps of the transfers still to do.

The only module of the planner that names can_storage's fluents; the planner uses it
when the model has them and `domain_heuristic` is on, and the generic RewardDistance
otherwise. For each candidate target shelf it counts the steps to deliver a held can
(retract, change shelf, extend, put down, as needed) and, per can still elsewhere, a
full transfer; the first transfer is cheaper when the arm is already at that can's
shelf. The smallest count over target shelves is h; `alternatives` gives every shelf's count,
for a search attempt that commits to one target.
"""

from __future__ import annotations

import numpy as np

from tamp_mj.planners.tamp.task import Task

FLUENTS = ("on-shelf", "holding", "working-shelf", "y_position_a")

# Steps of one full transfer from the target shelf: retract, change shelf, extend,
# move + pick up, retract, change shelf, extend, put down.
TRANSFER = 9


class CanStorageTransfers:
    """h(states): remaining primitive steps to gather every can on the cheapest target shelf."""

    name = "can_storage"

    def __init__(self, task: Task) -> None:
        self.front = float(task.non_fluents["MIN_Y"])

    @staticmethod
    def applies(task: Task) -> bool:
        """Whether the task has can_storage's fluents."""
        return all(name in task.state_names for name in FLUENTS) and "MIN_Y" in task.non_fluents

    def __call__(self, states) -> np.ndarray:
        """The steps to the cheapest target shelf, per state."""
        return self.alternatives(states).min(axis=1)

    def alternatives(self, states) -> np.ndarray:
        """The steps to gather every can on each shelf: (batch, shelves)."""
        on = np.asarray(states["on-shelf"], dtype=bool)            # (batch, cans, shelves)
        held = np.asarray(states["holding"], dtype=bool)            # (batch, cans)
        working = np.asarray(states["working-shelf"], dtype=bool)   # (batch, shelves)
        on_a_shelf = np.asarray(states["y_position_a"], dtype=float) >= self.front
        holding = held.any(axis=1)
        costs = []
        for target in range(on.shape[2]):
            at_target = working[:, target]
            deliver = np.where(at_target & on_a_shelf, 1, np.where(at_target, 2, on_a_shelf + 3))
            cost = np.where(holding, deliver, 0).astype(float)
            pending = ~on[:, :, target] & ~held                      # (batch, cans)
            count = pending.sum(axis=1)
            # The first can to fetch, if the arm is free: cheaper when it stands on the working shelf.
            here = (pending & (on & working[:, None, :]).any(axis=2)).any(axis=1)
            first = np.where(here, np.where(on_a_shelf, 6, 7), np.where(on_a_shelf, 9, 8))
            first = np.where(holding, TRANSFER, first)
            cost += np.where(count > 0, first + TRANSFER * (count - 1), 0)
            costs.append(cost)
        return np.stack(costs, axis=1)
