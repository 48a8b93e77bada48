"""Fuzzing both environments' action spaces: every element is decoded exactly, anything else is refused naming its field."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tamp_mj.envs import CanStorageEnv, CanStoragePhysicsEnv
from tamp_mj.errors import PreconditionError

ENCODINGS = ("multibinary", "discrete")


@functools.cache
def environment(kind: str, encoding: str) -> CanStorageEnv:
    """One environment per kind and encoding, built once: the physics one loads MuJoCo."""
    env = (CanStorageEnv if kind == "symbolic" else CanStoragePhysicsEnv)(instance=0, booleans=encoding)
    env.reset(seed=0)
    return env


BOUND = 10.0  # instance 0's shelf is 10 x 10
MOVES, BOOLEANS = 2, 12

move_values = st.floats(-BOUND, BOUND, allow_nan=False, width=32)
containers = st.sampled_from([list, tuple, lambda v: np.array(v, dtype=np.float32), lambda v: np.array(v, dtype=np.float64)])
valid_moves = st.tuples(st.lists(move_values, min_size=MOVES, max_size=MOVES), containers)
valid_bits = st.tuples(
    st.lists(st.sampled_from([0, 1]), min_size=BOOLEANS, max_size=BOOLEANS),
    st.sampled_from([list, lambda v: np.array(v, dtype=np.int8), lambda v: np.array(v, dtype=bool), lambda v: np.array(v, dtype=np.int64)]),
)
valid_primitive = st.tuples(st.integers(0, BOOLEANS), st.sampled_from([int, np.int64, np.int8, lambda v: np.array(v)]))


@settings(max_examples=150, deadline=None)
@given(encoding=st.sampled_from(ENCODINGS), moves=valid_moves, bits=valid_bits, primitive=valid_primitive)
def test_every_element_of_the_action_space_is_decoded_exactly(encoding, moves, bits, primitive):
    layout = environment("symbolic", encoding).actions
    (values, container), (flags, as_bits), (index, as_int) = moves, bits, primitive
    action = {"moves": container(values)}
    if encoding == "multibinary":
        action["booleans"] = as_bits(flags)
        true = {name for name, flag in zip(layout.booleans, flags) if flag}
    else:
        action["primitive"] = as_int(index)
        true = {layout.booleans[index - 1]} if index else set()
    decoded = layout.decode(action)
    assert [decoded[name] for name in layout.moves] == [float(v) for v in np.asarray(values, dtype=float)]
    assert {name for name, value in decoded.items() if value is True} == true
    assert set(decoded) == set(layout.moves) | true


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_samples_of_the_space_are_accepted(encoding):
    layout = environment("symbolic", encoding).actions
    layout.space.seed(0)
    for _ in range(50):
        layout.decode(layout.space.sample())


NOT_AN_ACTION = ["x", None, 3, [0.0, 0.0], np.zeros(MOVES + BOOLEANS), b"moves"]
BAD_MOVES = [[2, 1, 7], [2], np.zeros((2, 2)), [], "2 1", None, [True, False], [np.nan, 0], [np.inf, 0],
             [BOUND + 0.5, 0], [0, -BOUND - 1e-3], [1j, 0], ["1", "0"], [[1], [2]], object()]
BAD_BITS = [[0] * (BOOLEANS - 1), [0] * (BOOLEANS + 1), [2] + [0] * (BOOLEANS - 1), [-1] + [0] * (BOOLEANS - 1),
            [0.6] + [0] * (BOOLEANS - 1), "1" * BOOLEANS, None, np.zeros((BOOLEANS, 1)), [[0, 1]] * 6, 1]
BAD_PRIMITIVES = [BOOLEANS + 1, 999, -1, 1.5, 1.0, "1", None, True, False, np.array([1]), [1], np.float64(2)]

corruptions = st.one_of(
    st.tuples(st.just("action"), st.sampled_from(range(len(NOT_AN_ACTION)))),
    st.tuples(st.just("moves"), st.sampled_from(range(len(BAD_MOVES)))),
    st.tuples(st.just("part"), st.sampled_from(range(len(BAD_BITS)))),
    st.tuples(st.just("missing"), st.sampled_from(["moves", "part"])),
    st.tuples(st.just("extra"), st.sampled_from(["move", "Moves", "primitive", "booleans", "noop", "0"])),
)


def corrupted(layout, how: tuple[str, object]) -> tuple[object, str]:
    """An action the space does not contain, and the field its refusal must name."""
    kind, which = how
    part = "booleans" if layout.encoding == "multibinary" else "primitive"
    action = layout.encode({})
    if kind == "action":
        return NOT_AN_ACTION[which], "action"
    if kind == "moves":
        return {**action, "moves": BAD_MOVES[which]}, "moves"
    if kind == "part":
        bad = BAD_BITS[which] if part == "booleans" else BAD_PRIMITIVES[which % len(BAD_PRIMITIVES)]
        return {**action, part: bad}, part
    if kind == "missing":
        name = part if which == "part" else "moves"
        return {key: value for key, value in action.items() if key != name}, name
    if which in action:  # the other encoding's part is as foreign here as any other key
        which = which + "s"
    return {**action, which: 0}, which


@settings(max_examples=200, deadline=None)
@given(kind=st.sampled_from(["symbolic", "physics"]), encoding=st.sampled_from(ENCODINGS), how=corruptions)
def test_an_action_outside_the_space_is_refused_naming_its_field_and_changes_nothing(kind, encoding, how):
    env = environment(kind, encoding)
    action, field = corrupted(env.actions, how)
    before, steps = env.world.fluents(), env._steps
    with pytest.raises(PreconditionError) as caught:
        env.step(action)
    assert caught.value.action == field and caught.value.step == steps
    assert "\n" not in str(caught.value)
    after = env.world.fluents()
    assert env._steps == steps and all(np.array_equal(before[name], after[name]) for name in before)
