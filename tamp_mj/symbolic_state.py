"""The grounded symbolic state of a can_storage problem, as the physics layer reads and writes it."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from tamp_mj.errors import StateError


@dataclass(frozen=True)
class CanState:
    """Where one can is: the shelf it stands on (None while held) and its left/front corner."""

    shelf: str | None
    x: float
    y: float


@dataclass(frozen=True)
class SymbolicState:
    """The arm's pose, the working shelf, the held can and every can's place."""

    arm_x: float
    arm_y: float
    working_shelf: str
    held_can: str | None
    cans: Mapping[str, CanState] = field(default_factory=dict)

    @classmethod
    def from_fluents(
        cls, fluents: Mapping[str, np.ndarray], shelves: Sequence[str], cans: Sequence[str]
    ) -> "SymbolicState":
        """Reads a state from pyRDDLGym's lifted fluent arrays (as in `sampler.subs`)."""
        on_shelf = np.asarray(fluents["on-shelf"], dtype=bool).reshape(len(cans), len(shelves))
        holding = np.asarray(fluents["holding"], dtype=bool).reshape(len(cans))
        working = np.asarray(fluents["working-shelf"], dtype=bool).reshape(len(shelves))
        if working.sum() != 1:
            names = [s for s, w in zip(shelves, working) if w]
            raise StateError(f"working-shelf: exactly one shelf must be the working shelf, got {names}")
        if holding.sum() > 1:
            names = [c for c, h in zip(cans, holding) if h]
            raise StateError(f"holding: at most one can may be held, got {names}")
        xs = np.asarray(fluents["x_position_c"], dtype=float).reshape(len(cans))
        ys = np.asarray(fluents["y_position_c"], dtype=float).reshape(len(cans))
        can_states = {}
        for i, can in enumerate(cans):
            places = [s for s, on in zip(shelves, on_shelf[i]) if on]
            if holding[i] and places:
                raise StateError(f"on-shelf({can}, {places[0]}): a held can is on no shelf")
            if not holding[i] and len(places) != 1:
                raise StateError(f"on-shelf({can}, ?s): a can stands on exactly one shelf, got {places}")
            can_states[can] = CanState(places[0] if places else None, float(xs[i]), float(ys[i]))
        return cls(
            arm_x=float(fluents["x_position_a"]),
            arm_y=float(fluents["y_position_a"]),
            working_shelf=shelves[int(np.argmax(working))],
            held_can=cans[int(np.argmax(holding))] if holding.any() else None,
            cans=can_states,
        )

    def to_fluents(self, shelves: Sequence[str], cans: Sequence[str]) -> dict[str, np.ndarray]:
        """Writes the state as pyRDDLGym's lifted fluent arrays."""
        on_shelf = np.zeros((len(cans), len(shelves)), dtype=bool)
        for i, can in enumerate(cans):
            shelf = self.cans[can].shelf
            if shelf is not None:
                on_shelf[i, shelves.index(shelf)] = True
        return {
            "on-shelf": on_shelf,
            "holding": np.array([can == self.held_can for can in cans], dtype=bool),
            "working-shelf": np.array([s == self.working_shelf for s in shelves], dtype=bool),
            "x_position_a": np.float64(self.arm_x),
            "y_position_a": np.float64(self.arm_y),
            "x_position_c": np.array([self.cans[c].x for c in cans], dtype=float),
            "y_position_c": np.array([self.cans[c].y for c in cans], dtype=float),
        }

    def cans_on(self, shelf: str) -> list[str]:
        """The cans standing on a shelf, in instance order."""
        return [name for name, can in self.cans.items() if can.shelf == shelf]

    def goal_reached(self) -> bool:
        """Whether every can stands on one and the same shelf."""
        shelves = {can.shelf for can in self.cans.values()}
        return len(shelves) == 1 and None not in shelves
