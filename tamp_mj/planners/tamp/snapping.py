"""Snapping moves onto landmarks: the exact model's rates tell which fluents a move moves, and how fast."""

from __future__ import annotations

import numpy as np

from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.sensitivity import sensitivity


def snap(dynamics: Dynamics, states: dict, moves: np.ndarray, landmarks: np.ndarray, radius: float,
         nearest: int = 2, rates: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """Variants of each move whose components land a real fluent they move exactly on a landmark within `radius`.

    Per component the `nearest` landmark corrections are tried, and every combination
    of them: (rows, variants, dims), NaN where a variant has no landmark in reach.
    `rates` is `sensitivity(dynamics, states)` where the caller has it already.
    """
    rows, dims = moves.shape
    base, rates = sensitivity(dynamics, states) if rates is None else rates
    options = []                                                                # per component: (rows, nearest + 1)
    for d in range(dims):
        # Only the entries this component moves can be snapped: gather them first (a few of many).
        count = max(int((rates[:, d] != 0.0).sum(axis=1).max(initial=0)), 1)
        first = np.argsort(rates[:, d] == 0.0, axis=1, kind="stable")[:, :count]
        rate = np.take_along_axis(rates[:, d], first, axis=1)                  # (rows, moved entries)
        value = np.take_along_axis(base, first, axis=1)
        moving = rate != 0.0
        predicted = value + rate * moves[:, d:d + 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            # The move that lands the entry exactly on the landmark: (landmark - value) / rate.
            aimed = (landmarks[:, None, :] - value[:, :, None]) / np.where(moving, rate, 1.0)[:, :, None]
        gap = np.abs(landmarks[:, None, :] - predicted[:, :, None])
        aimed = np.where(moving[:, :, None] & (gap <= radius), aimed, np.nan).reshape(rows, -1)
        order = np.argsort(np.where(np.isnan(aimed), np.inf, np.abs(aimed - moves[:, d:d + 1])), axis=1)
        ordered = aimed[np.arange(rows)[:, None], order]
        options.append(np.concatenate([moves[:, d:d + 1], _distinct_columns(ordered, nearest)], axis=1))
    combos = np.array(np.meshgrid(*[np.arange(nearest + 1)] * dims, indexing="ij")).reshape(dims, -1).T[1:]
    return np.stack([np.stack([options[d][:, c[d]] for d in range(dims)], axis=1) for c in combos], axis=1)


def _distinct_columns(sorted_values: np.ndarray, count: int) -> np.ndarray:
    """Per row, the first `count` distinct non-NaN values of an already sorted row (NaNs last), NaN-padded."""
    rows = sorted_values.shape[0]
    out = np.full((rows, count), np.nan)
    if sorted_values.shape[1] == 0:
        return out
    # A value is new when it differs from every value kept before it; in a row sorted by
    # distance from one point, equal values are not always adjacent, so compare with all earlier ones.
    values = sorted_values[:, : max(count * 8, count)]
    same = np.abs(values[:, :, None] - values[:, None, :]) <= 1e-12
    earlier = np.tril(np.ones((values.shape[1], values.shape[1]), bool), -1)
    new = ~np.isnan(values) & ~(same & earlier[None]).any(axis=2)
    rank = np.cumsum(new, axis=1) - 1
    keep = new & (rank < count)
    r, c = np.nonzero(keep)
    out[r, rank[r, c]] = values[r, c]
    return out
