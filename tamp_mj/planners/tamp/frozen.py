"""Fluents a boolean action freezes: real fluents some move changes before it and no move changes after it.

Putting a can down freezes its position (a move no longer carries it); retracting the
arm changes which fluents move but freezes none it does not also reset. Where a boolean
freezes a fluent, the place it is done at lasts: the search tries it at several.
"""

from __future__ import annotations

import numpy as np

from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.snapping import sensitivity


def real_entries(dynamics: Dynamics, states: dict) -> np.ndarray:
    """The real fluents of a batch of states, flattened: (rows, entries), in `sensitivity`'s order."""
    return np.concatenate([np.asarray(states[n], dtype=float).reshape(len(states[n]), -1)
                           for n in dynamics.real_states], axis=1)


def frozen_entries(dynamics: Dynamics, before: dict, after: dict) -> np.ndarray:
    """Per row, the real entries some move component changes in `before` and none changes in `after`: (rows, entries)."""
    if not dynamics.real_states or dynamics.dims == 0:
        return np.zeros((len(next(iter(before.values()))), 0), bool)
    _, rates_before = sensitivity(dynamics, before)
    _, rates_after = sensitivity(dynamics, after)
    return (rates_before != 0.0).any(axis=1) & ~(rates_after != 0.0).any(axis=1)
