"""The protocol every arm speaks: the scene builds it in, the executor drives it, the abstraction reads it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, Sequence

import mujoco
import numpy as np

from tamp_mj.layout import Layout
from tamp_mj.symbolic_state import SymbolicState

if TYPE_CHECKING:
    from tamp_mj.problem import Problem  # the problem imports the arms' limits


@dataclass(frozen=True)
class Primitive:
    """One RDDL primitive, as the executor asks an arm to enact it.

    kind: 'move' (x, then y), 'extend', 'retract', 'change-shelf', 'pick-up', 'put-down',
    'close-on-air' (a sampled failed pick-up of `can`) or 'hold' (a step the domain did not apply)."""

    kind: str
    can: str | None = None


@dataclass(frozen=True)
class Segment:
    """A stretch of motion: the actuators' set-points pass through `points` (one row per set-point,
    one column per actuator) in order, and the executor waits for the arm to settle at the last.

    `release` is the can whose grasp weld is switched off before the segment starts; `grasp` the can
    whose weld is switched on after it settles, if the arm's grip touches it then. `memory`, if given,
    is written into `data.userdata` once the segment has settled: what the arm must remember about the
    step to read its pose back (the Jaco's reach ahead of the RDDL tip while it holds a can)."""

    points: np.ndarray
    release: str | None = None
    grasp: str | None = None
    memory: tuple[float, ...] | None = None


@dataclass(frozen=True)
class Refusal:
    """A step the arm cannot do, found before anything is sent: what went wrong and the fluent it breaks."""

    outcome: str
    """'unreachable', 'IK failed', 'joint limit', 'collision with board s2', ..."""
    fluent: str


@dataclass(frozen=True)
class ArmPose:
    """What the arm's pose says about the RDDL arm: its x and tip y in RDDL units, and the height (m)
    of the board top it works at."""

    x: float
    y: float
    board: float


class Rig(Protocol):
    """An arm compiled into one scene: the indices it needs and what it does with them."""

    hand: int
    """The body a grasp weld ties a can to."""

    grip_geoms: tuple[int, ...]
    """The geoms that may touch the can they grasp."""

    dofs: np.ndarray
    """The arm's degrees of freedom (velocity indices), for the settle test."""

    speeds: np.ndarray
    """Mean speed of each actuator's set-point along a segment (m/s or rad/s)."""

    def home(self, data: mujoco.MjData, state: SymbolicState) -> np.ndarray:
        """Writes the arm's joints for `state` into `data.qpos` and returns the actuators' set-points there."""

    def motion(self, primitive: Primitive, before: SymbolicState, after: SymbolicState, ctrl: np.ndarray,
               data: mujoco.MjData) -> Sequence[Segment] | Refusal:
        """The segments that take the arm from `before` (set-points `ctrl`) to `after`, or why it cannot.

        `data` is physics as it is when the step starts: what the arm's sensors would see (where a can
        really stands, or sits in the hand), for an arm that aims by them."""

    def pose(self, data: mujoco.MjData) -> ArmPose:
        """The RDDL arm that the physical arm shows."""

    def grips(self, can_geom: int, touching: set[frozenset[int]]) -> bool:
        """Whether the grip touches a can from both sides, so that closing on it holds it."""

    def settled(self, data: mujoco.MjData, ctrl: np.ndarray) -> bool:
        """Whether every servoed joint is at its set-point and the arm is still."""


class Arm(Protocol):
    """An arm family member: how it lays out and builds a scene, and binds to the compiled model.

    Its limits are tamp_mj.arms.limits', found by `name`."""

    name: str
    hand_body: str
    """The full name of the body a grasp weld ties a can to."""

    front_posts: bool
    """Whether the rack may stand on posts at its front corners (an arm that swings out beside the rack may not)."""

    post_setback: float
    """Metres the rack's posts stand out from the boards' corners, clear of the arm's hand."""

    def make_layout(self, problem: Problem) -> Layout:
        """The metric geometry this arm needs: its scale, board pitch and can radii."""

    def build(self, spec: mujoco.MjSpec, layout: Layout) -> None:
        """Adds the arm, sized for `layout`, to the scene's spec."""

    def bind(self, model: mujoco.MjModel, layout: Layout) -> Rig:
        """The arm as compiled into `model`."""

    def hand_camera(self, layout: Layout) -> tuple[str, list[float]]:
        """The body that rides the lift (it follows the working shelf and the rail) and where, in its frame,
        the camera that looks into the working shelf at the hand stands."""
