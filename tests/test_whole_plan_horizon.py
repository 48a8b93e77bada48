"""The whole-plan stage's rollout horizon: a closed loop's shortening plans reuse the program compiled for its first."""

from __future__ import annotations

from tamp_mj import load_problem
from tamp_mj.planners.tamp import compiled
from tamp_mj.planners.tamp.task import Task
from tamp_mj.planners.tamp.whole_plan import _key, rollout_horizon

SETTINGS = (64, 0.1, 10.0)


def _task() -> Task:
    problem = load_problem(1, "stochastic")
    return Task.from_model(problem.model, problem.domain_path, problem.instance_path)


def test_with_nothing_compiled_a_plan_gets_its_power_of_two_bucket_capped_at_the_model_horizon():
    task = _task()
    assert rollout_horizon(task, 5, *SETTINGS) == 16
    assert rollout_horizon(task, 17, *SETTINGS) == 32
    assert rollout_horizon(task, task.horizon + 3, *SETTINGS) == task.horizon + 3
    assert rollout_horizon(task, task.horizon - 1, *SETTINGS) == task.horizon


def test_a_shorter_plan_reuses_the_shortest_longer_horizon_already_compiled_for_the_task():
    task = _task()
    # Entered as built, without compiled.cached: that would turn JAX's persistent cache on for the
    # rest of this process, which the stored-program tests must see off.
    for horizon in (64, 128):
        compiled._cache[_key(task, horizon, *SETTINGS)] = object()
    try:
        assert rollout_horizon(task, 10, *SETTINGS) == 64
        assert rollout_horizon(task, 40, *SETTINGS) == 64
        assert rollout_horizon(task, 70, *SETTINGS) == 128
        # Other settings are other programs: nothing compiled for them.
        assert rollout_horizon(task, 10, 32, 0.1, 10.0) == 16
    finally:
        for horizon in (64, 128):
            compiled._cache.pop(_key(task, horizon, *SETTINGS), None)
