"""Executes a plan in physics, step by step, and checks after each step that physics agrees with the RDDL prediction."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Iterable, Protocol, Sequence

import mujoco
import numpy as np

from tamp_mj.abstraction import POSITION_TOLERANCE, FluentValues, contact_pairs, fluent_values, read_fluents, read_state, state_of
from tamp_mj.actions import Action, boolean_parts, describe, split
from tamp_mj.arms import DEFAULT_ARM
from tamp_mj.arms.base import Primitive, Refusal, Segment
from tamp_mj.errors import PhysicsError
from tamp_mj.pipeline import is_concurrent, predicted_parts
from tamp_mj.problem import Problem
from tamp_mj.scene import Scene, build_scene
from tamp_mj.simulator import Simulator
from tamp_mj.symbolic_state import SymbolicState
from tamp_mj.transition import Transition

CONTROL_PERIOD = 0.01
"""Seconds of simulated time between two updates of the actuators' set-points (5 physics steps)."""

SETTLE_SPEED = 0.005
"""m/s under which every can must move for a motion to count as finished (the arm has its own test)."""

SETTLE_TIMEOUT = 2.0
"""Simulated seconds a motion may take to settle after its path ends; blocked motions stop here."""

MAX_SPEED = 20.0
"""m/s: no part of the scene moves anywhere near this fast unless the simulation has blown up."""

WARNINGS = tuple(mujoco.mjtWarning(i).name for i in range(mujoco.mjtWarning.mjNWARNING.value))


@dataclass(frozen=True)
class Mismatch:
    """A fluent whose physical value disagrees with the prediction, at one plan step."""

    step: int
    fluent: str
    predicted: bool | float
    physical: bool | float
    when: str = "after the step"
    """When physics was read: 'after the step', or 'before replanning' (found by resync)."""

    def __str__(self) -> str:
        late = "" if self.when == "after the step" else f" ({self.when})"
        return f"step {self.step}: {self.fluent}: predicted {_show(self.predicted)}, physics {_show(self.physical)}{late}"


@dataclass(frozen=True)
class StepRecord:
    """What one plan step did in physics and whether the mirror agreed with the prediction."""

    step: int
    action: str
    outcome: str
    predicted: FluentValues
    physical: FluentValues
    mismatches: tuple[Mismatch, ...]
    """Every disagreement: after each part of a concurrent step, after the step, and before replanning."""
    settled: bool
    sim_seconds: float
    goal_reached: bool
    reward: float = 0.0

    @property
    def consistent(self) -> bool:
        """Whether every fluent agreed."""
        return not self.mismatches


class Observer(Protocol):
    """Something that watches an execution: a video recorder, for instance."""

    frame_period: float

    def begin_step(self, step: int, action: str, predicted: SymbolicState) -> None:
        """Called before a step's motion starts, with the state it should reach."""

    def frame(self, data: mujoco.MjData) -> None:
        """Called every `frame_period` simulated seconds."""

    def end_step(self, record: StepRecord, data: mujoco.MjData) -> None:
        """Called once a step has settled and been checked."""


@dataclass
class Timing:
    """Wall-clock seconds spent stepping physics (reading back and the arm's motion planning included), in
    the arm's motion planning alone (IK and checks), and in the observer."""

    physics: float = 0.0
    motion: float = 0.0
    observer: float = 0.0
    sim: float = 0.0
    physics_steps: int = 0


class Executor:
    """Drives a problem's scene through plan steps that pyRDDLGym predicts, recording the mirror's verdict."""

    def __init__(
        self, problem: Problem, seed: int = 0, scene: Scene | None = None, observer: Observer | None = None,
        arm: str = DEFAULT_ARM,
    ) -> None:
        self.problem = problem
        self.scene = scene if scene is not None else build_scene(problem, arm)
        self.model = self.scene.model
        self.data = self.scene.make_data()
        self.rig = self.scene.rig
        self.simulator = Simulator(problem, seed=seed)
        self.concurrent = is_concurrent(problem)
        self.observer = observer
        self.ctrl = self.data.ctrl.copy()
        self.records: list[StepRecord] = []
        self.timing = Timing()
        self._next_frame = 0.0
        self._settled = True
        self._action = "start"
        self._healthy_time = float(self.data.time)
        # The cans come to rest on their boards before the first step.
        self._settle()

    def run(self, actions: Iterable[Action], stop_at_mismatch: bool = False) -> list[StepRecord]:
        """Executes actions in order until the goal is reached (or a mismatch, if asked to stop there)."""
        done = []
        for action in actions:
            record = self.step(action)
            done.append(record)
            if record.goal_reached or (stop_at_mismatch and not record.consistent):
                break
        return done

    def step(self, action: Action) -> StepRecord:
        """Predicts a step symbolically, enacts the predicted outcome in physics, and compares the two."""
        action = self.simulator.check(action)
        started = time.perf_counter()
        observer_before = self.timing.observer
        index, before = len(self.records), self.simulator.state
        self._action = describe(action)
        transition = self.simulator.step(action)
        if self.observer is not None:
            self._observe(self.observer.begin_step, index, self._action, transition.state)
        sim_start = self.data.time
        self._settled = True
        self._refusals: list[Refusal] = []
        if self.concurrent:
            outcome, part_mismatches = self._enact_parts(index, action, before, transition)
        else:
            outcome, part_mismatches = self._enact(action, before, transition), ()
        predicted = fluent_values(self.problem, transition.state)
        physical = read_fluents(self.scene, self.data)
        refused = tuple(
            Mismatch(index, r.fluent, predicted[r.fluent], physical[r.fluent], when=f"refused: {r.outcome}") for r in self._refusals
        )
        record = StepRecord(
            step=index,
            action=self._action,
            outcome=outcome,
            predicted=predicted,
            physical=physical,
            mismatches=_first_seen(refused + part_mismatches + compare(index, predicted, physical)),
            settled=self._settled,
            sim_seconds=self.data.time - sim_start,
            goal_reached=transition.goal_reached,
            reward=transition.reward,
        )
        self.records.append(record)
        if self.observer is not None:
            self._observe(self.observer.end_step, record, self.data)
        self.timing.physics += time.perf_counter() - started - (self.timing.observer - observer_before)
        self.timing.sim += record.sim_seconds
        return record

    def read_state(self) -> SymbolicState:
        """The symbolic state physics is in (StateError if none)."""
        return read_state(self.scene, self.data)

    def recheck(self) -> tuple[Mismatch, ...]:
        """Disagreements between physics now and the last step's prediction that the step's check did not see.

        A can pushed after the step was checked is one: it is returned with when='before replanning',
        and the executor's record of that step is replaced by one that lists it, so `records` (and a
        second recheck) count it once."""
        if not self.records:
            return ()
        last = self.records[-1]
        known = {m.fluent for m in last.mismatches}
        found = compare(last.step, last.predicted, read_fluents(self.scene, self.data))
        late = tuple(replace(m, when="before replanning") for m in found if m.fluent not in known)
        if late:
            self.records[-1] = replace(last, mismatches=last.mismatches + late)
        return late

    def resync(self) -> SymbolicState:
        """Makes the prediction start from where physics is, for replanning; returns that state.

        First `recheck`s, so that a disagreement the last step's check missed is in `records` before
        anything else, even when the state is refused. Fluents on which the mirror agreed keep their
        predicted values: physics matches them within tolerance, and an exact planner must not chase
        sub-millimetre servo noise (a tip 0.0005 units behind a can it touched would make it back off
        and realign). Every fluent on which physics disagreed takes the physical value; StateError,
        and the prediction unchanged, if the result is no state of the domain."""
        self.recheck()
        values = read_fluents(self.scene, self.data)
        if self.records:
            last = self.records[-1]
            disagreed = {m.fluent for m in compare(last.step, last.predicted, values)}
            values = {name: (value if name in disagreed else last.predicted[name]) for name, value in values.items()}
        state = state_of(self.problem, values)
        self.simulator.set_state(state)
        return state

    # -- enacting a predicted outcome -------------------------------------------------------

    def _enact_parts(self, index: int, action: Action, before: SymbolicState, transition: Transition) -> tuple[str, tuple[Mismatch, ...]]:
        """A concurrent step as its parts in pipeline order, physics checked after each part but the last.

        The step's own check covers the last part; a fluent that disagrees after several parts is
        recorded once, when first seen (see _first_seen)."""
        parts = predicted_parts(self.problem, before, action, transition)
        if not parts:
            return self._enact(action, before, transition), ()
        outcomes, mismatches = [], []
        for i, part in enumerate(parts):
            name = describe(part.action)
            outcomes.append(f"{name}: {self._enact(part.action, part.before, part.transition)}")
            if i < len(parts) - 1:
                found = compare(index, fluent_values(self.problem, part.transition.state), read_fluents(self.scene, self.data))
                mismatches += [replace(m, when=f"after {name}") for m in found]
        return "; ".join(outcomes), tuple(mismatches)

    def _enact(self, action: Action, before: SymbolicState, transition: Transition) -> str:
        after = transition.state
        booleans = boolean_parts(action)
        if len(booleans) != 1:
            # Moves, or a no-op: x then y as far as the domain let them go.
            return self._perform(Primitive("move"), before, after) or _move_outcome(action, transition)
        if not transition.applied:
            return self._perform(Primitive("hold"), before, after) or "not applied"
        lifted, objects = split(booleans[0])
        if lifted == "pick-up":
            can = objects[0]
            success = np.asarray(transition.fluents["pick-up-success"]).reshape(-1)[self.problem.cans.index(can)]
            if not success:
                # The sampled failure: the raised gripper closes on air.
                return self._perform(Primitive("close-on-air", can), before, after) or "failed: closed on air"
            return self._perform(Primitive("pick-up", can), before, after) or "applied"
        if lifted == "put-down":
            return self._perform(Primitive("put-down", objects[0]), before, after) or "applied"
        kind = {"extend-to-shelf": "extend", "retract-off-shelf": "retract"}.get(lifted, lifted)
        return self._perform(Primitive(kind), before, after) or "applied"

    def _perform(self, primitive: Primitive, before: SymbolicState, after: SymbolicState) -> str | None:
        """Asks the arm for the primitive's motion and drives it; the refusal's outcome if the arm cannot,
        with the arm left where it was (the step's mismatches then name the fluent it breaks)."""
        started = time.perf_counter()
        motion = self.rig.motion(primitive, before, after, self.ctrl, self.data)
        self.timing.motion += time.perf_counter() - started
        if isinstance(motion, Refusal):
            self._refusals.append(motion)
            self._settle()
            return motion.outcome
        for segment in motion:
            self._drive(segment)
        return None

    def _drive(self, segment: Segment) -> None:
        """One segment: release a can if asked, follow its set-points, settle, grasp a can if asked."""
        if segment.release is not None:
            self.data.eq_active[self.scene.welds[segment.release]] = 0
        self._move(segment.points)
        if segment.grasp is not None:
            self._engage(segment.grasp)
        if segment.memory is not None:
            self.data.userdata[: len(segment.memory)] = segment.memory

    def _engage(self, can: str) -> None:
        """Switches the can's weld on, at the pose it has now, if and only if the arm's grip touches it."""
        scene, data = self.scene, self.data
        if not self.rig.grips(scene.can_geoms[can], contact_pairs(data)):
            return
        weld = scene.welds[can]
        hand, body = self.rig.hand, scene.can_bodies[can]
        # relpose is the can's pose in the hand's frame: zero error, so the weld engages without a jump.
        rel_pos = data.xmat[hand].reshape(3, 3).T @ (data.xpos[body] - data.xpos[hand])
        rel_quat = np.zeros(4)
        hand_inverse = np.zeros(4)
        mujoco.mju_negQuat(hand_inverse, data.xquat[hand])
        mujoco.mju_mulQuat(rel_quat, hand_inverse, data.xquat[body])
        self.model.eq_data[weld, 0:3] = 0.0
        self.model.eq_data[weld, 3:6] = rel_pos
        self.model.eq_data[weld, 6:10] = rel_quat
        data.eq_active[weld] = 1

    # -- driving the actuators ----------------------------------------------------------------

    def _move(self, points: np.ndarray) -> None:
        """Drives the set-points through `points` (rows) along a smooth path, then waits for the arm and cans to settle.

        Each stretch between two points takes the time its slowest actuator needs at the rig's speeds;
        one smoothstep over the whole path starts and ends it at rest."""
        path = np.vstack([self.ctrl, points])
        # Smoothstep peaks at 1.5 times its mean speed.
        stretch = 1.5 * np.max(np.abs(np.diff(path, axis=0)) / self.rig.speeds, axis=1)
        elapsed = np.concatenate([[0.0], np.cumsum(stretch)])
        ticks = int(np.ceil(elapsed[-1] / CONTROL_PERIOD))
        for tick in range(1, ticks + 1):
            s = tick / ticks
            when = s * s * (3.0 - 2.0 * s) * elapsed[-1]
            self._tick(_along(path, elapsed, when))
        self.ctrl = path[-1].copy()
        self._settle()

    def _settle(self) -> None:
        """Holds the set-points until the arm and cans are still; at least one tick, so contacts are fresh."""
        waited = 0.0
        while True:
            self._tick(self.ctrl)
            waited += CONTROL_PERIOD
            if self._is_settled():
                return
            if waited >= SETTLE_TIMEOUT:
                self._settled = False
                return

    def _tick(self, ctrl: np.ndarray) -> None:
        data = self.data
        data.ctrl[:] = ctrl
        steps = int(round(CONTROL_PERIOD / self.model.opt.timestep))
        mujoco.mj_step(self.model, data, nstep=steps)
        self.timing.physics_steps += steps
        self._check_health()
        if self.observer is not None and data.time >= self._next_frame:
            self._observe(self.observer.frame, data)
            self._next_frame += self.observer.frame_period

    def _is_settled(self) -> bool:
        if not self.rig.settled(self.data, self.ctrl):
            return False
        can_dofs = [d + i for d in self.scene.can_dofs.values() for i in range(3)]
        return bool(np.max(np.abs(self.data.qvel[can_dofs])) <= SETTLE_SPEED)

    def _check_health(self) -> None:
        data = self.data
        # MuJoCo resets the data, clock included, when a position, velocity or acceleration goes
        # bad: the failure lies in this tick, which began at the last healthy check.
        where = f"step {len(self.records)} ({self._action}), t = {self._healthy_time:.3f}-{self._healthy_time + CONTROL_PERIOD:.3f} s"
        for kind, name in enumerate(WARNINGS):
            if data.warning[kind].number > 0:
                info = data.warning[kind].lastinfo
                raise PhysicsError(f"{where}: MuJoCo warned {name} (info {info}){self._culprit(kind, info)}; the simulation is unstable")
        bad = np.flatnonzero(~np.isfinite(data.qvel))
        if bad.size or not np.all(np.isfinite(data.qpos)):
            culprit = f" at {self._body_of_dof(int(bad[0]))}" if bad.size else ""
            raise PhysicsError(f"{where}: positions or velocities became NaN or infinite{culprit}")
        fastest = int(np.argmax(np.abs(data.qvel)))
        if abs(data.qvel[fastest]) > MAX_SPEED:
            raise PhysicsError(f"{where}: {self._body_of_dof(fastest)} moves at {abs(data.qvel[fastest]):.3g} m/s; the simulation blew up")
        self._healthy_time = float(data.time)

    def _culprit(self, kind: int, info: int) -> str:
        """' at body can_c1 (joint can_c1)' for MuJoCo's bad-value warnings, whose info is an index into qpos or qvel."""
        model, warning = self.model, mujoco.mjtWarning
        if kind == warning.mjWARN_BADQPOS and 0 <= info < model.nq:
            joint = int(np.flatnonzero(model.jnt_qposadr <= info)[-1])
            return f" at {self._body_of_dof(int(model.jnt_dofadr[joint]))}"
        if kind in (warning.mjWARN_BADQVEL, warning.mjWARN_BADQACC) and 0 <= info < model.nv:
            return f" at {self._body_of_dof(info)}"
        return ""

    def _body_of_dof(self, dof: int) -> str:
        """'body can_c1 (joint can_c1)': what a degree of freedom moves, for an error message."""
        model = self.model
        body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.dof_bodyid[dof])) or f"#{model.dof_bodyid[dof]}"
        joint = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(model.dof_jntid[dof])) or f"#{model.dof_jntid[dof]}"
        return f"body {body} (joint {joint})"

    def _observe(self, callback, *args) -> None:
        started = time.perf_counter()
        callback(*args)
        self.timing.observer += time.perf_counter() - started


def compare(step: int, predicted: FluentValues, physical: FluentValues) -> tuple[Mismatch, ...]:
    """Every fluent whose physical value differs from the predicted one: booleans exactly, positions within
    tolerance; a value that is not a finite number never agrees."""
    mismatches = []
    for name, value in predicted.items():
        seen = physical[name]
        if isinstance(value, (bool, np.bool_)):
            differs = bool(value) != bool(seen)
        else:
            # Written so that NaN, which compares false with everything, counts as a disagreement.
            differs = not abs(float(value) - float(seen)) <= POSITION_TOLERANCE
        if differs:
            mismatches.append(Mismatch(step, name, value, seen))
    return tuple(mismatches)


def consistency_rate(records: Sequence[StepRecord]) -> float:
    """The fraction of steps at which the mirror agreed (1.0 for no steps)."""
    return sum(r.consistent for r in records) / len(records) if records else 1.0


def _first_seen(mismatches: tuple[Mismatch, ...]) -> tuple[Mismatch, ...]:
    """Each fluent's first mismatch: a step's record lists the fluents that disagreed, each once."""
    first: dict[str, Mismatch] = {}
    for mismatch in mismatches:
        first.setdefault(mismatch.fluent, mismatch)
    return tuple(first.values())


def _along(path: np.ndarray, elapsed: np.ndarray, when: float) -> np.ndarray:
    """The set-points `when` seconds along a path whose points are reached at `elapsed`."""
    if elapsed[-1] <= 0.0:
        return path[-1]
    i = int(np.clip(np.searchsorted(elapsed, when, side="right") - 1, 0, len(path) - 2))
    span = elapsed[i + 1] - elapsed[i]
    blend = 0.0 if span <= 0.0 else (when - elapsed[i]) / span
    return path[i] + blend * (path[i + 1] - path[i])


def _move_outcome(action: Action, transition: Transition) -> str:
    """'applied', or which of a step's moves the domain blocked."""
    if boolean_parts(action):
        return "not applied" if not transition.applied else "applied"
    blocked = [
        f"move_{axis} blocked" for axis in ("x", "y")
        if float(action.get(f"move_{axis}", 0.0)) != 0.0 and bool(transition.fluents[f"break_{axis}"])
    ]
    return ", ".join(blocked) if blocked else "applied"


def _show(value: bool | float) -> str:
    return str(bool(value)).lower() if isinstance(value, (bool, np.bool_)) else f"{float(value):.3f}"
