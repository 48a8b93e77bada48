"""One episode loop for every caller: plan, execute in a world, replan every K steps, stop with a reason.

A *world* is anything that steps a grounded action and reports where it got: the exact RDDL
simulator (`SimulatorWorld`) or the physics executor with its mirror (`ExecutorWorld`). The CLI
(`tamp_mj.run`), the experiments (`tamp_mj.experiments.closed_loop`) and the Gymnasium environments
(`tamp_mj.envs`) all step worlds through this module.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Mapping, Protocol

import numpy as np
from numpy.typing import ArrayLike

from tamp_mj.abstraction import FluentValues, read_fluents, state_of
from tamp_mj.actions import Action
from tamp_mj.errors import PhysicsError, PlanningError, PreconditionError, StateError
from tamp_mj.executor import Executor, Observer
from tamp_mj.planners.base import PlanResult
from tamp_mj.problem import Problem
from tamp_mj.arms import DEFAULT_ARM
from tamp_mj.scene import Scene, build_scene
from tamp_mj.simulator import Simulator
from tamp_mj.symbolic_state import SymbolicState


@dataclass(frozen=True)
class WorldStep:
    """What one step did in a world: the state it reports, the reward, the goal, and the mirror's verdict."""

    index: int
    action: Action
    state: SymbolicState | None
    fluents: FluentValues
    reward: float
    goal_reached: bool
    consistent: bool
    record: Any
    """The world's own record of the step: a `Transition` or a `StepRecord`."""


class World(Protocol):
    """Something that steps a problem's actions and reports the state, the reward and the goal."""

    problem: Problem

    def reset(self, seed: int | None = None) -> None:
        """Returns to the instance's initial state; a seed restarts the noise."""

    def step(self, action: Action) -> WorldStep:
        """Applies one step (PhysicsError if a physical world blows up)."""

    def state(self) -> SymbolicState:
        """The state to plan from now (StateError if the world is in no symbolic state)."""

    def recheck(self, step: WorldStep) -> WorldStep:
        """The last step as the world judges it now: inconsistent if the world has since disagreed with its prediction."""

    def fluents(self) -> FluentValues:
        """The grounded state fluents the world shows now, in RDDL notation."""


class SimulatorWorld:
    """The exact RDDL dynamics as a world: the state it reports is the state it computed."""

    def __init__(self, problem: Problem, seed: int = 0, strict: bool = False) -> None:
        self.problem = problem
        self.strict = strict
        self.simulator = Simulator(problem, seed=seed)
        self.steps = 0

    def reset(self, seed: int | None = None) -> None:
        """Returns to the initial state; a seed restarts the noise."""
        self.simulator.reset(seed)
        self.steps = 0

    def step(self, action: Action) -> WorldStep:
        """One exact step (PreconditionError for a strict world's action that does nothing)."""
        transition = self.simulator.step(action, strict=self.strict)
        self.steps += 1
        return WorldStep(
            index=self.steps - 1,
            action=action,
            state=transition.state,
            fluents=state_fluents(self.problem, transition.fluents),
            reward=transition.reward,
            goal_reached=transition.goal_reached,
            consistent=True,
            record=transition,
        )

    def state(self) -> SymbolicState:
        """The simulator's state."""
        return self.simulator.state

    def recheck(self, step: WorldStep) -> WorldStep:
        """The step unchanged: the exact dynamics never disagree with themselves."""
        return step

    def fluents(self) -> FluentValues:
        """Every grounded state fluent of the domain now."""
        return state_fluents(self.problem, self.simulator.env.sampler.subs)


class ExecutorWorld:
    """Physics as a world: each step predicted by the simulator, enacted in MuJoCo and read back through the abstraction."""

    def __init__(self, executor: Executor, seed: int = 0) -> None:
        self.executor = executor
        self.problem = executor.problem
        self.scene = executor.scene
        self.seed = seed

    @classmethod
    def build(
        cls, problem: Problem, seed: int = 0, scene: Scene | None = None, observer: Observer | None = None,
        arm: str = DEFAULT_ARM,
    ) -> "ExecutorWorld":
        """A world around a new executor of the problem (on `scene` if given, else a new one with `arm`)."""
        return cls(Executor(problem, seed=seed, scene=scene if scene is not None else build_scene(problem, arm), observer=observer), seed)

    def reset(self, seed: int | None = None) -> None:
        """A fresh executor of the same kind on the same scene: the cans back in place, the noise restarted (from `seed` if given)."""
        self.seed = self.seed if seed is None else seed
        self.executor = type(self.executor)(self.problem, seed=self.seed, scene=self.scene, observer=self.executor.observer)

    def step(self, action: Action) -> WorldStep:
        """Predicts, enacts and compares one step (PhysicsError on a blow-up)."""
        record = self.executor.step(action)
        try:
            state = state_of(self.problem, record.physical)
        except StateError:
            state = None
        return WorldStep(
            index=record.step,
            action=action,
            state=state,
            fluents=record.physical,
            reward=record.reward,
            goal_reached=record.goal_reached,
            consistent=record.consistent,
            record=record,
        )

    def state(self) -> SymbolicState:
        """The prediction before any step; afterwards the state physics is in, which the prediction adopts."""
        if not self.executor.records:
            return self.executor.simulator.state
        return self.executor.resync()

    def recheck(self, step: WorldStep) -> WorldStep:
        """The step with the disagreements physics shows since it was checked (a can pushed before replanning), if any.

        The executor's record of the step is the verdict, whether `state()` or this call found them."""
        self.executor.recheck()
        record = self.executor.records[step.index]
        return step if record is step.record else replace(step, consistent=record.consistent, record=record)

    def fluents(self) -> FluentValues:
        """The fluents physics shows, read through the abstraction."""
        return read_fluents(self.scene, self.executor.data)


def state_fluents(problem: Problem, subs: Mapping[str, ArrayLike]) -> FluentValues:
    """The domain's grounded state fluents, named in RDDL notation ('on-shelf(c0, s1)'), from pyRDDLGym's lifted arrays."""
    model = problem.model
    values: FluentValues = {}
    for name in model.state_fluents:
        flat = _as_list(subs[name])
        for grounded, value in zip(model.variable_groundings[name], flat):
            values[rddl_name(model, grounded)] = value
    return values


def rddl_name(model: Any, grounded: str) -> str:
    """'on-shelf___c0__s1' as RDDL writes it: 'on-shelf(c0, s1)'."""
    name, objects = model.parse_grounded(grounded)
    return f"{name}({', '.join(objects)})" if objects else name


def _as_list(value: Any) -> list:
    array = np.asarray(value).reshape(-1)
    return [bool(v) if array.dtype == bool else float(v) for v in array]


class Stop(str, enum.Enum):
    """Why an episode ended."""

    GOAL = "goal"
    HORIZON = "horizon"
    PLAN_ENDED = "plan_ended"
    EMPTY_PLAN = "empty_plan"
    MISMATCH = "mismatch"
    NO_STATE = "no_state"
    PLANNER_FAILED = "planner_failed"
    PHYSICS_FAILED = "physics_failed"


FAILURES = (Stop.PLANNER_FAILED, Stop.PHYSICS_FAILED)
"""Stops at which the episode was cut short by an error, not by the world or the plan."""


PlanFunction = Callable[[SymbolicState, int], PlanResult]
"""plan(state to plan from, how many plans were made before) -> PlanResult."""


@dataclass
class PlanCall:
    """One call of the planner during an episode."""

    planner: str
    from_step: int
    steps: int
    seconds: float
    info: dict = field(default_factory=dict)
    """The planner's details (search, optimiser, timings), without a training curve's every point."""
    error: str | None = None
    """Why the call failed (it returned no plan), or None."""


@dataclass
class Episode:
    """What an episode did: its steps, the plans it made, and why it stopped."""

    steps: list[WorldStep] = field(default_factory=list)
    plans: list[PlanCall] = field(default_factory=list)
    planning_seconds: float = 0.0
    stop: Stop = Stop.PLAN_ENDED
    reason: str = "the plan ended"
    error: Exception | None = None

    @property
    def goal_reached(self) -> bool:
        """Whether the last step reached the goal."""
        return bool(self.steps) and self.steps[-1].goal_reached


def run_episode(
    world: World,
    plan: PlanFunction,
    horizon: int,
    replan: int | None = None,
    stop_at_mismatch: bool = False,
    on_step: Callable[[WorldStep], None] | None = None,
    on_replan: Callable[[int], None] | None = None,
    on_late: Callable[[WorldStep], None] | None = None,
) -> Episode:
    """Plans from the world's state, executes (replanning every `replan` steps, once if None) and stops with a reason.

    Stops at the goal, at the horizon, when an open-loop plan ends or a plan is empty, at the first
    mirror disagreement if asked (one found when reading the state to replan from included), when
    physics is in no symbolic state to replan from, and, with the steps so far kept, when the
    planner fails (PlanningError, PreconditionError) or physics blows up (PhysicsError). A step
    found inconsistent only when replanning replaces its earlier verdict in the episode, and is
    handed to `on_late`."""
    episode = Episode()
    state = world.state()
    while len(episode.steps) < horizon:
        started = time.perf_counter()
        try:
            result = plan(state, len(episode.plans))
        except (PlanningError, PreconditionError) as error:
            seconds = time.perf_counter() - started
            episode.planning_seconds += seconds
            info = getattr(error, "info", {})
            episode.plans.append(PlanCall(
                str(info.get("planner", "")), len(episode.steps), 0, seconds, _details(info), error=str(error)
            ))
            return _stopped(episode, Stop.PLANNER_FAILED, f"the planner failed after {len(episode.steps)} steps: {error}", error)
        episode.planning_seconds += time.perf_counter() - started
        episode.plans.append(PlanCall(result.planner, len(episode.steps), len(result.actions), result.plan_seconds, _details(result.info)))
        actions = result.actions[:replan] if replan else result.actions
        if not actions:
            return _stopped(episode, Stop.EMPTY_PLAN, "the planner returned an empty plan")
        for action in actions[: horizon - len(episode.steps)]:
            try:
                step = world.step(action)
            except PhysicsError as error:
                return _stopped(episode, Stop.PHYSICS_FAILED, f"physics failed: {error}", error)
            episode.steps.append(step)
            if on_step is not None:
                on_step(step)
            if step.goal_reached:
                return _stopped(episode, Stop.GOAL, "the goal was reached")
            if stop_at_mismatch and not step.consistent:
                return _stopped(episode, Stop.MISMATCH, "the mirror disagreed (on_mismatch=stop)")
        if len(episode.steps) >= horizon:
            break
        if not replan:
            return episode
        no_state: StateError | None = None
        try:
            state = world.state()
        except StateError as error:
            no_state = error
        # Reading the state may have shown physics disagreeing with the last step after its check.
        last = world.recheck(episode.steps[-1])
        if last is not episode.steps[-1]:
            episode.steps[-1] = last
            if on_late is not None:
                on_late(last)
            if stop_at_mismatch and not last.consistent:
                return _stopped(episode, Stop.MISMATCH, "the mirror disagreed before replanning (on_mismatch=stop)")
        if no_state is not None:
            return _stopped(episode, Stop.NO_STATE, f"cannot replan: physics is in no symbolic state ({no_state})")
        if on_replan is not None:
            on_replan(len(episode.steps))
    return _stopped(episode, Stop.HORIZON, f"the horizon ({horizon} steps) was reached")


def _details(info: Mapping[str, Any]) -> dict:
    """A planner's details as an episode keeps them: all but a training curve's every point."""
    return {key: value for key, value in info.items() if key != "curve"}


def _stopped(episode: Episode, stop: Stop, reason: str, error: Exception | None = None) -> Episode:
    episode.stop, episode.reason, episode.error = stop, reason, error
    return episode
