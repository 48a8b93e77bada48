"""The can_storage heuristic's look-ahead: whether the cans still to come fit on a shelf, each carried straight in."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tamp_mj.geometry import Rect
from tamp_mj.planners.tamp.can_storage_heuristic import NO_ROOM, CanStorageTransfers
from tamp_mj.planners.tamp.compiled import batch_states
from tamp_mj.planners.tamp.shelf_packing import ShelfGeometry, deepest_spot, fits
from tamp_mj.planners.tamp.task import Task

ROOT = Path(__file__).resolve().parents[1]
SQUARE = ShelfGeometry(Rect(0.0, 0.0, 3.0, 3.0), arm_width=0.5, reach=1.0)
UNIT = [1.0, 1.0]


def test_a_can_goes_to_the_back_of_the_leftmost_free_column():
    assert deepest_spot(SQUARE, np.zeros((0, 4)), 1.0, 1.0) == (0.0, 2.0)
    # The first column is taken to its back: the next can stops in front of the one there, or goes to the next column's back.
    assert deepest_spot(SQUARE, np.array([[0.0, 2.0, 1.0, 1.0]]), 1.0, 1.0) == (1.0, 2.0)


def test_a_can_in_the_front_row_closes_its_column_to_everything_behind_it():
    front_row = np.array([[0.0, 0.0, 1.0, 1.0], [1.0, 0.0, 1.0, 1.0], [2.0, 0.0, 1.0, 1.0]])
    assert deepest_spot(SQUARE, front_row, 1.0, 1.0) is None
    assert not fits(SQUARE, front_row, [UNIT])
    assert fits(SQUARE, front_row[:2], [UNIT, UNIT, UNIT])  # the third column holds three, one behind the other
    assert not fits(SQUARE, front_row[:2], [UNIT] * 4)


def test_a_can_beside_the_arms_path_only_stops_the_arm_and_the_carried_can_may_reach_past_it():
    wide_arm = ShelfGeometry(Rect(0.0, 0.0, 3.0, 3.0), arm_width=2.0, reach=0.5)
    # A can flush against the placed one's left side: the arm (2 wide, centred on the can) sweeps over the placed one.
    beside = np.array([[1.5, 1.0, 1.0, 1.0]])
    assert deepest_spot(wide_arm, beside, 0.5, 0.5) == (1.0, 1.0 + 0.5)  # the arm's tip stops at its front, the can `reach` ahead
    # With the arm as narrow as the can, nothing is in the way: the can goes to the back.
    narrow_arm = ShelfGeometry(Rect(0.0, 0.0, 3.0, 3.0), arm_width=0.5, reach=0.5)
    assert deepest_spot(narrow_arm, beside, 0.5, 0.5) == (0.0, 2.5)


def test_the_tight_instance_fits_its_cans_on_the_second_shelf_and_not_on_the_first_before_a_can_is_moved():
    task = Task.load(ROOT / "rddl" / "domain_concurrent.rddl", ROOT / "tests" / "data" / "tight_3x3.rddl")
    h = CanStorageTransfers(task)
    states = batch_states([task.initial], task.state_names, 1)
    on = np.asarray(states["on-shelf"], bool)
    assert [bool(h._packable(states, on[:, :, shelf])[0]) for shelf in range(3)] == [False, True, True]
    # s1 holds three of the six cans: three transfers (8 + 9 + 9 steps from off the shelves), and more as they do not fit.
    assert h.alternatives(states)[0, 0] == 8 + 9 + 9 + NO_ROOM


def test_a_held_can_carried_far_ahead_of_the_arm_needs_that_much_more_free_depth():
    # A 3 x 3 shelf whose middle and right columns are closed at the front; the left one has 1.5 free in front of a can.
    placed = np.array([[0.0, 1.5, 1.0, 1.0], [1.0, 0.0, 1.0, 1.0], [2.0, 0.0, 1.0, 1.0]])
    assert fits(SQUARE, placed, np.zeros((0, 2)), held=(1.0, 1.0, 0.2))
    assert not fits(SQUARE, placed, np.zeros((0, 2)), held=(1.0, 1.0, 0.8))
    # Picked up at its front edge, the same can would fit: a can still to come is taken as picked up so.
    assert fits(SQUARE, placed, [UNIT])
