"""Fluents a boolean action freezes: real fluents some move changes before it and no move changes after it.

Putting a can down freezes its position (a move no longer carries it); retracting the
arm changes which fluents move but freezes none it does not also reset. Where a boolean
freezes a fluent, the place it is done at lasts: the search tries it at several.
"""

from __future__ import annotations

import numpy as np

from tamp_mj.planners.tamp.dynamics import Dynamics


def real_entries(dynamics: Dynamics, states: dict) -> np.ndarray:
    """The real fluents of a batch of states, flattened: (rows, entries), in `sensitivity`'s order."""
    return np.concatenate([np.asarray(states[n], dtype=float).reshape(len(states[n]), -1)
                           for n in dynamics.real_states], axis=1)


def frozen_entries(rates_before: np.ndarray, rates_after: np.ndarray) -> np.ndarray:
    """Per row, the real entries some move component changes before and none changes after: (rows, entries).

    The rates are `sensitivity`'s, (rows, dims, entries), of the states before and after the boolean."""
    return (rates_before != 0.0).any(axis=1) & ~(rates_after != 0.0).any(axis=1)
