"""JaxPlan over the whole plan: pyRDDLGym-jax's backprop planner optimises the moves of the skeleton the search found."""

from __future__ import annotations

import time
from dataclasses import dataclass

import jax
import numpy as np
import optax

from tamp_mj.planners.jaxplan.library import logic
from tamp_mj.planners.jaxplan.library import planner as jp
from tamp_mj.planners.jaxplan.skeleton import SKELETON_KEY, JaxSkeletonPlan
from tamp_mj.planners.tamp.compiled import bucket, cached, float64, is_cached, task_key
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.plan import Step
from tamp_mj.planners.tamp.task import State, Task


@dataclass
class Optimised:
    """What JaxPlan did to one plan: its iterations, their cost, and which iterate was best by exact return."""

    steps: list[Step]
    horizon: int
    iterations: int
    compile_seconds: float
    seconds: float
    best_iteration: int
    first_return: float
    best_return: float
    returns: list[float]

    @property
    def seconds_per_iteration(self) -> float:
        """Mean wall time of one iteration (update and exact test rollouts)."""
        return self.seconds / max(self.iterations, 1)


@dataclass
class _Compiled:
    planner: jp.JaxBackpropPlanner
    seconds: float
    runs: int = 0


def _key(task: Task, horizon: int, batch: int, learning_rate: float, weight: float) -> tuple:
    """The cache key of the task's whole-plan programs for one horizon and setting."""
    return ("whole_plan",) + task_key(task) + (horizon, batch, learning_rate, weight)


def rollout_horizon(task: Task, length: int, batch: int, learning_rate: float, weight: float) -> int:
    """The rollout horizon for a plan of `length` steps: the shortest one already compiled for the task that fits it, else its bucket.

    A plan shorter than the horizon is padded with steps that do nothing, so a closed loop,
    whose plans shorten as the goal nears, compiles JaxPlan's programs once per task, for
    its first plan, instead of once per power of two it passes (minutes each on a loaded 2-core CPU).
    """
    longest = max(task.horizon, length)
    candidates, horizon = [], bucket(length, 16)
    while True:
        candidates.append(min(horizon, longest))
        if horizon >= longest:
            break
        horizon *= 2
    built = [h for h in candidates if is_cached(_key(task, h, batch, learning_rate, weight))]
    return built[0] if built else candidates[0]


def _compiled(task: Task, horizon: int, batch: int, learning_rate: float, weight: float) -> _Compiled:
    def build() -> _Compiled:
        started = time.perf_counter()
        planner = jp.JaxBackpropPlanner(
            rddl=task.model,
            plan=JaxSkeletonPlan(),
            batch_size_train=batch,
            batch_size_test=batch,
            rollout_horizon=horizon,
            optimizer=optax.adam,
            optimizer_kwargs={"learning_rate": learning_rate},
            pgpe=None,
            compiler=logic.DefaultJaxRDDLCompilerWithGrad,
            compiler_kwargs={
                "sigmoid_weight": weight, "use_sigmoid_ste": False, "use_tanh_ste": False,
                "use_if_else_ste": False, "use_logic_ste": False, "print_warnings": False, "use64bit": True,
            },
        )
        return _Compiled(planner, time.perf_counter() - started)

    return cached(_key(task, horizon, batch, learning_rate, weight), build)


def optimise_plan(dynamics: Dynamics, start: State, steps: list[Step], iterations: int, batch: int,
                  learning_rate: float, weight: float, seed: int, cold: bool) -> Optimised:
    """Runs JaxPlan on the plan's skeleton: booleans fixed, the move steps' values trained from the plan's (or from ~0)."""
    task = dynamics.task
    horizon = rollout_horizon(task, len(steps), batch, learning_rate, weight)
    with float64():
        compiled = _compiled(task, horizon, batch, learning_rate, weight)
        planner = compiled.planner
        booleans = {n: np.zeros((horizon,) + task.action_shape(n), dtype=np.float64) for n in dynamics.boolean_names}
        free = np.zeros(horizon, dtype=np.float64)
        guess = {name: np.zeros((horizon,) + task.action_shape(name), dtype=np.float64) for name in task.real_actions}
        for t, step in enumerate(steps):
            for b in step.booleans:
                booleans[b.name][(t,) + b.index] = 1.0
            if step.is_move:
                free[t] = 1.0
                for name, value in dynamics.unflatten(step.move if step.move is not None else np.zeros(dynamics.dims)).items():
                    guess[name][t] = value
        hyperparams = {name: 1.0 for name in task.model.action_fluents}
        hyperparams[SKELETON_KEY] = {**booleans, "free__": free}
        started = time.perf_counter()
        generator = planner.optimize_generator(
            key=jax.random.PRNGKey(seed), epochs=iterations, train_seconds=1e9,
            policy_hyperparams=hyperparams, subs=dict(start), guess=None if cold else guess,
            print_summary=False, print_progress=False, test_rolling_window=1,
        )
        returns, best_params, best_iteration, first_iteration_seconds = [], None, 0, 0.0
        for callback in generator:
            if not returns:
                first_iteration_seconds = time.perf_counter() - started
            returns.append(float(np.max(callback["test_return"])))
            best_params = callback["best_params"]
            best_iteration = int(callback["last_iteration_improved"])
        total = time.perf_counter() - started
        # XLA compiles the update and test programs in the first iteration of a planner's first run.
        compile_seconds = compiled.seconds + (first_iteration_seconds if compiled.runs == 0 else 0.0)
        run_seconds = total - (first_iteration_seconds if compiled.runs == 0 else 0.0)
        compiled.runs += 1
        optimised_steps = []
        for t, step in enumerate(steps):
            if step.is_move:
                move = dynamics.flatten({name: np.asarray(best_params[name][t]) for name in task.real_actions})
                optimised_steps.append(Step(move, (), "jaxplan"))
            else:
                optimised_steps.append(step)
    return Optimised(
        steps=optimised_steps, horizon=horizon, iterations=len(returns), compile_seconds=compile_seconds,
        seconds=run_seconds, best_iteration=best_iteration,
        first_return=returns[0] if returns else float("nan"),
        best_return=max(returns) if returns else float("nan"), returns=returns,
    )
