"""The 'jaxplan' planner: search on the RDDL model for the skeleton, JaxPlan's gradient for the moves, judged in pyRDDLGym."""

from __future__ import annotations

import sys
import time
from collections import Counter
from typing import Any, Mapping

import numpy as np

from tamp_mj.planners.base import PlanResult
from tamp_mj.planners.tamp.can_storage_heuristic import CanStorageTransfers
from tamp_mj.planners.tamp.compiled import batch_states, cached, files_key, is_cached, task_key
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.exact_check import judge
from tamp_mj.planners.tamp.options import OPTIONS, TampOptions
from tamp_mj.planners.tamp.plan import KnownSteps, Step, rollout, same_state, trajectory
from tamp_mj.planners.tamp.postprocess import merge_concurrent, polish, tidy_moves
from tamp_mj.planners.tamp.proposer import MoveProposer
from tamp_mj.planners.tamp.reward_distance import RewardDistance
from tamp_mj.planners.tamp.search import Search, SearchFailed
from tamp_mj.planners.tamp.task import State, Task
from tamp_mj.problem import Problem
from tamp_mj.symbolic_state import SymbolicState

NAME = "jaxplan"

# The last plan returned per task, for closed-loop reuse.
_last_plans: dict[tuple, list[Step]] = {}


@OPTIONS.planner
def plan_jaxplan(
    problem: Problem, state: SymbolicState | None = None, seed: int = 0, options: Mapping[str, Any] | None = None
) -> PlanResult:
    """The registry's entry: plans for a can_storage problem from `state` (the initial state if None)."""
    task = cached(("task",) + files_key(problem.domain_path, problem.instance_path),
                  lambda: Task.from_model(problem.model, problem.domain_path, problem.instance_path))
    start = task.initial if state is None else state.to_fluents(problem.shelves, problem.cans)
    return plan_task(task, start, seed, options)


def plan_task(task: Task, start: State | None = None, seed: int = 0, options: Mapping[str, Any] | None = None) -> PlanResult:
    """Plans for any RDDL task from `start` (its initial state if None)."""
    started = time.perf_counter()
    opts = TampOptions.from_mapping(dict(options or {}))
    start = {n: np.asarray(v) for n, v in (start or task.initial).items()}
    log = _logger(opts.progress)
    key = ("dynamics",) + task_key(task) + (opts.weight,)
    # Compiling is paid by the first call of a process only; later calls report 0.
    first_call = not is_cached(key)
    dynamics = cached(key, lambda: Dynamics(task, opts.weight))
    compile_seconds = dynamics.compile_seconds if first_call else 0.0
    goal_distance = RewardDistance(task)
    if float(goal_distance(batch_states([start], task.state_names, 1))[0]) == 0.0:
        return PlanResult(NAME, [], time.perf_counter() - started, {"success": True, "steps": 0, "reused": False})
    reused = _reuse(dynamics, start, opts)
    if reused is not None:
        return _result(task, dynamics, start, reused, seed, started, {"reused": True})

    use_domain = opts.domain_heuristic and CanStorageTransfers.applies(task)
    heuristic = CanStorageTransfers(task) if use_domain else goal_distance
    proposer = MoveProposer(
        dynamics, opts.samples, opts.iterations, opts.sample_range, opts.learning_rate, opts.final_weight,
        opts.snap_radius if opts.snap else 0.0, opts.move_candidates, np.random.default_rng(seed), screen=opts.screen,
        sampling=opts.sampling,
    )
    log(f"searching with the {heuristic.name} heuristic ...")
    try:
        search = Search(task, dynamics, heuristic, proposer, opts, seed).run(start)
    except SearchFailed as failure:
        failure.info = {"search": {"heuristic": heuristic.name, **failure.info}, "proposer": proposer.stats.as_dict(),
                        "compile_seconds": compile_seconds, "seconds": time.perf_counter() - started}
        raise
    first_plan = time.perf_counter() - started
    # The post-passes and the final cut roll out plans that mostly share their steps.
    known = KnownSteps(dynamics)
    if opts.shorten:
        steps = polish(dynamics, start, search.macros, known)
    else:
        steps = tidy_moves(dynamics, start, search.steps, known)
    log(f"search plan: {len(search.steps)} steps ({len(steps)} after shortening), "
        f"{search.expanded} states expanded in {search.seconds:.1f} s")
    info: dict[str, Any] = {
        "reused": False,
        "time_to_first_plan": first_plan,
        "compile_seconds": compile_seconds,
        "search": {"heuristic": heuristic.name, "expanded": search.expanded, "varied": search.varied, "resampled": search.resampled,
                   "refined": search.refined, "generated": search.generated, "seconds": search.seconds, "steps": len(search.steps), "after_shortening": len(steps),
                   "attempts": search.attempts, "first_plan_seconds": search.first_plan_seconds},
        "proposer": proposer.stats.as_dict(),
    }
    if _runs_jaxplan(opts.jaxplan, task) and any(s.is_move for s in steps):
        steps, info["jaxplan"] = _jaxplan(dynamics, start, steps, opts, seed, log)
    else:
        info["jaxplan"] = {"ran": False, "kept": "search", "setting": opts.jaxplan}
    return _result(task, dynamics, start, steps, seed, started, info, merge=opts.merge, known=known)


def _runs_jaxplan(setting: str, task: Task) -> bool:
    """Whether the whole-plan JaxPlan stage runs: 'auto' runs it where it can raise the exact return, in a stochastic model."""
    return setting == "true" or (setting == "auto" and task.stochastic)


def _jaxplan(dynamics: Dynamics, start: State, steps: list[Step], opts: TampOptions, seed: int, log):
    """JaxPlan over the whole plan; its best iterate replaces the search's moves only if its exact return is higher."""
    from tamp_mj.planners.tamp.whole_plan import optimise_plan  # imports pyRDDLGym-jax's planner: stochastic models only

    task = dynamics.task
    cold = opts.jaxplan_init == "cold"
    result = optimise_plan(dynamics, start, steps, opts.jaxplan_iterations, opts.jaxplan_batch, opts.jaxplan_lr,
                           opts.jaxplan_weight, seed, cold)
    reached = rollout(dynamics, start, [steps, result.steps]).goal_step
    # JaxPlan's rollouts ignore termination: the reward is earned at every step from the goal on.
    # Deterministic: the search plan's exact return in that sense; stochastic: JaxPlan's first iterate.
    gamma = task.model.discount
    baseline = (sum(gamma ** t for t in range(reached[0] - 1, result.horizon)) if not task.stochastic
                else result.first_return)
    better = reached[1] is not None and result.best_return > baseline + 1e-9
    moves = sum(s.is_move for s in steps)
    log(f"JaxPlan: {result.iterations} iterations, {result.seconds_per_iteration * 1000:.1f} ms each, best at "
        f"{result.best_iteration}; kept the {'JaxPlan' if better else 'search'} plan")
    info = {
        "ran": True, "init": opts.jaxplan_init, "iterations": result.iterations,
        "seconds": result.seconds, "seconds_per_iteration": result.seconds_per_iteration,
        "compile_seconds": result.compile_seconds, "best_iteration": result.best_iteration,
        "iteration0_reached_goal": result.first_return > 0.0, "first_return": result.first_return,
        "best_return": result.best_return, "baseline_return": baseline,
        "kept": "jaxplan" if better else "search",
        "moves_from_optimizer": moves if better else 0, "moves": moves,
    }
    return (tidy_moves(dynamics, start, result.steps) if better else steps), info


def _reuse(dynamics: Dynamics, start: State, opts: TampOptions) -> list[Step] | None:
    """The shortest suffix of the previous plan that still reaches the goal from `start`, if reuse is on.

    A start equal to the task's initial state begins a new episode: it is planned afresh,
    so that an episode's plans do not depend on earlier episodes in the process.
    """
    task = dynamics.task
    key = task_key(task)
    if not opts.reuse or key not in _last_plans or same_state(task, start, task.initial):
        return None
    previous = _last_plans[key]
    suffixes = [previous[i:] for i in range(len(previous))]
    reached = rollout(dynamics, start, suffixes).goal_step
    working = [i for i, step in enumerate(reached) if step is not None]
    if not working:
        return None
    best = max(working)
    return suffixes[best][: reached[best]]


def _result(task: Task, dynamics: Dynamics, start: State, steps: list[Step], seed: int, started: float,
            info: dict[str, Any], merge: bool = False, known: KnownSteps | None = None) -> PlanResult:
    """The plan cut at its goal, merged where the domain allows, judged in pyRDDLGym, and remembered for reuse.

    `known`: the exact steps the post-passes ran."""
    visited, reached = trajectory(dynamics, start, steps, known)
    if reached is not None:
        steps, visited = steps[:reached], visited[:reached + 1]
    if merge:
        merged = merge_concurrent(dynamics, start, steps, visited)
        info["merged_steps"] = len(steps) - len(merged)
        steps = merged
    _last_plans[task_key(task)] = list(steps)
    actions = [step.action(dynamics) for step in steps]
    verdict = judge(task, start, actions, seed)
    if verdict.success:
        actions = actions[: verdict.steps]
    # A merged concurrent step carries its move beside booleans: count every step that moves.
    origins = Counter(step.origin or "unknown" for step in steps if step.move is not None and np.any(step.move))
    info.update({
        "moves_by_origin": dict(sorted(origins.items())),
        "success": verdict.success if not task.stochastic else reached is not None,
        "steps": len(actions),
        "judged": {"simulator": "pyRDDLGym", "success": verdict.success, "steps": verdict.steps,
                   "return": verdict.discounted_return, "noise_seed": seed if task.stochastic else None},
        "determinized_goal_step": reached,
    })
    return PlanResult(NAME, actions, time.perf_counter() - started, info)


def _logger(enabled: bool):
    def log(message: str) -> None:
        if enabled:
            print(f"[jaxplan] {message}", file=sys.stderr)
    return log
