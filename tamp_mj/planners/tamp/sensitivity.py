"""How a move moves each real fluent: the exact model's rates, read off by finite differences and kept per state."""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from tamp_mj.planners.tamp.compiled import batch_states
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.task import State

# States whose rates a search keeps: a few thousand expanded states and their children.
KEPT = 20000
# The tiny move the rates are read off at (RDDL units).
PROBE = 1e-6


def sensitivity(dynamics: Dynamics, states: dict) -> tuple[np.ndarray, np.ndarray]:
    """How each move component moves each real fluent from each state: (values (rows, entries), rates (rows, dims, entries)).

    Read off the exact model by finite differences at a tiny move (either sign): the
    dynamics are piecewise linear in the move, and a far move may be blocked where a
    tiny one is not. Rates within 1e-6 of an integer are that integer, so that a move
    computed from them lands exactly where it is aimed.
    """
    rows = len(next(iter(states.values())))
    if not dynamics.real_states:
        return np.zeros((rows, 0)), np.zeros((rows, dynamics.dims, 0))
    _, _, _, first, _ = dynamics.macro(*probes(dynamics, states))
    return rates_from(dynamics, first, rows)


def probes(dynamics: Dynamics, states: dict) -> tuple[dict, np.ndarray, dict, np.ndarray]:
    """The macro rows `sensitivity` runs for a batch of states: each with no move, then a tiny move along each component,
    either sign (states, moves, booleans, has_boolean)."""
    rows = len(next(iter(states.values())))
    dims = dynamics.dims
    trials = [np.zeros((rows, dims))]
    trials += [np.tile(sign * PROBE * np.eye(dims)[d], (rows, 1)) for d in range(dims) for sign in (1.0, -1.0)]
    tiled = {n: np.concatenate([v] * len(trials)) for n, v in states.items()}
    no_booleans = {n: np.zeros((rows * len(trials),) + dynamics.task.action_shape(n), bool) for n in dynamics.boolean_names}
    return tiled, np.concatenate(trials), no_booleans, np.zeros(rows * len(trials), bool)


def rates_from(dynamics: Dynamics, first: dict, rows: int) -> tuple[np.ndarray, np.ndarray]:
    """`sensitivity` of `rows` states from the states their probe rows reach after the move (the macro step's `first`)."""
    dims = dynamics.dims
    entries = np.concatenate([first[n].reshape(len(first[n]), -1) for n in dynamics.real_states], axis=1)
    entries = entries.reshape(1 + 2 * dims, rows, -1)
    base = entries[0]
    rates = []
    for d in range(dims):
        ahead, behind = (entries[1 + 2 * d] - base) / PROBE, (base - entries[2 + 2 * d]) / PROBE
        rate = np.where(np.abs(ahead) > 0.5, ahead, behind)
        rate = np.where(np.abs(rate - np.round(rate)) < 1e-6, np.round(rate), rate)
        rates.append(np.where(np.abs(rate) > 0.5, rate, 0.0))
    return base, np.stack(rates, axis=1)


class Sensitivities:
    """`sensitivity` per state, computed once for each state object a search holds and looked up afterwards.

    The search asks for the rates of the same state several times (sampling, snapping and
    spreading from it, and as the state a boolean leaves): one batch per call computes
    the states it has not seen. An entry keeps its state alive, so that the state's id
    stays its own while the entry lasts. `macro` reads the rates of states the search
    will ask for off a macro batch it runs anyway: a program call less.
    """

    def __init__(self, dynamics: Dynamics) -> None:
        self.dynamics = dynamics
        self._kept: OrderedDict[int, tuple[State, np.ndarray, np.ndarray]] = OrderedDict()

    def __call__(self, states: list[State]) -> tuple[np.ndarray, np.ndarray]:
        """The values and rates of each state, in order: (rows, entries) and (rows, dims, entries)."""
        missing = self._missing(states)
        if missing:
            names = self.dynamics.task.state_names
            self._keep(missing, *sensitivity(self.dynamics, batch_states(missing, names, len(missing))))
        for state in states:
            self._kept.move_to_end(id(state))
        rows = [self._kept[id(s)] for s in states]
        while len(self._kept) > KEPT:
            self._kept.popitem(last=False)
        return np.stack([r[1] for r in rows]), np.stack([r[2] for r in rows])

    def macro(self, states: dict, moves: np.ndarray, booleans: dict, has_boolean: np.ndarray, rates_of: list[State]):
        """`dynamics.macro` of a batch, which also runs the probe rows of the states of `rates_of` not kept yet, and keeps
        their rates."""
        missing = self._missing(rates_of) if self.dynamics.real_states and self.dynamics.dims else []
        if not missing:
            return self.dynamics.macro(states, moves, booleans, has_boolean)
        rows = len(moves)
        extra = probes(self.dynamics, batch_states(missing, self.dynamics.task.state_names, len(missing)))
        joined = [{n: np.concatenate([a[n], b[n]]) for n in a} if isinstance(a, dict) else np.concatenate([a, b])
                  for a, b in zip((states, moves, booleans, has_boolean), extra)]
        out = self.dynamics.macro(*joined)
        self._keep(missing, *rates_from(self.dynamics, {n: v[rows:] for n, v in out[3].items()}, len(missing)))
        return tuple({n: v[:rows] for n, v in part.items()} if isinstance(part, dict) else part[:rows] for part in out)

    def _missing(self, states: list[State]) -> list[State]:
        """The distinct states of `states` whose rates are not kept yet."""
        return list({id(s): s for s in states if id(s) not in self._kept}.values())

    def _keep(self, states: list[State], values: np.ndarray, rates: np.ndarray) -> None:
        """Keeps each state's values and rates (rows of `values` and `rates`, in order)."""
        for i, state in enumerate(states):
            self._kept[id(state)] = (state, values[i], rates[i])
