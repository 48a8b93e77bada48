"""Judges a plan the only way that counts: by running it in pyRDDLGym's exact simulator of the task's own model."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from pyRDDLGym.core.env import RDDLEnv

from tamp_mj.actions import Action
from tamp_mj.planners.tamp.compiled import task_key
from tamp_mj.planners.tamp.task import State, Task

_environments: dict[tuple, RDDLEnv] = {}


@dataclass(frozen=True)
class Verdict:
    """Whether the plan earned the reward in pyRDDLGym, at which step, and the return up to there."""

    success: bool
    steps: int
    discounted_return: float


def judge(task: Task, start: State, actions: Sequence[Action], seed: int) -> Verdict:
    """Runs `actions` from `start` in pyRDDLGym (noise drawn from `seed` in a stochastic model) until reward is earned."""
    key = task_key(task)
    if key not in _environments:
        _environments[key] = RDDLEnv(task.model, None)
    env = _environments[key]
    env.reset(seed=seed)
    env.sampler.subs.update({name: np.copy(value) for name, value in start.items()})
    env.done = False
    total, discount = 0.0, float(task.model.discount)
    for step, action in enumerate(actions, start=1):
        _, reward, terminated, _, _ = env.step(dict(action))
        total += discount ** (step - 1) * float(reward)
        if reward > 0:
            return Verdict(True, step, total)
        env.done = False
    return Verdict(False, len(actions), total)
