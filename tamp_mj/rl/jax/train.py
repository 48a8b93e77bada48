"""Training PPO-jax on the functional environment: a progress bar, the saved policy, the learning curve and a JSON summary."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from dataclasses import asdict
from typing import Any

import jax
import numpy as np

from tamp_mj.actions import describe
from tamp_mj.envs.functional import EnvParams, make
from tamp_mj.rl.curves import WINDOW, Curve, plot_run
from tamp_mj.rl.jax.network import ActorCritic
from tamp_mj.rl.jax.policy import save_policy
from tamp_mj.rl.jax.ppo import CHUNK, PPOConfig, make_ppo
from tamp_mj.rl.jax.task import LearningTask
from tamp_mj.rl.run_folder import run_folder

PPO = PPOConfig(environments=512, rollout=32, epochs=4, minibatches=8)
"""PPO-jax's hyperparameters: 16,384 steps per update."""

MASKED = True
"""Primitives whose preconditions fail are masked (tamp_mj.rl.jax.mask)."""

TRAINING_HORIZON = 100
"""Training episodes are cut at 100 steps (the instances' horizon is 200; the reference plans take 8 to 18):
more episodes start from the initial state, where the evaluation starts."""


def train(config, pool: EnvParams | None = None, problem=None, observed: tuple[str, ...] = ()) -> dict[str, Any]:
    """Trains on `config`'s instance (or on `pool`, instances of one size, observing the non-fluents `observed`);
    writes the run's files and returns the summary."""
    from tqdm import tqdm

    env, params = make(instance=config.instance, domain=config.domain, booleans="discrete", problem=problem)
    pool = jax.tree_util.tree_map(lambda x: x[None], params) if pool is None else pool
    task = LearningTask(env, pool, config.shaped, TRAINING_HORIZON, observed, MASKED)
    seen = task.observation
    network = ActorCritic(task.table.n, seen.low, seen.high, PPO.hidden, masked=MASKED)
    updates = CHUNK * max(1, math.ceil(config.steps / (PPO.batch * CHUNK)))
    with run_folder(config.folder):  # a training stopped before it saves leaves no folder behind
        ppo = dataclasses.replace(PPO, entropy=config.entropy)
        init, chunk = make_ppo(network, task.reset, task.step, ppo, updates)
        curve, totals = Curve(), {"episodes": 0, "successes": 0}
        started = time.perf_counter()
        runner = init(jax.random.PRNGKey(config.seed))
        bar = tqdm(total=updates * PPO.batch, desc="training", unit="step", file=sys.stderr, mininterval=2.0)
        compile_seconds = None
        for done in range(0, updates, CHUNK):
            before = time.perf_counter() - started
            runner, metrics = chunk(runner)
            metrics = jax.tree_util.tree_map(np.asarray, metrics)
            after = time.perf_counter() - started
            if compile_seconds is None:
                compile_seconds = after
            _record(curve, metrics, done, before, after)
            totals["episodes"] += int(metrics["episodes"].sum())
            totals["successes"] += int(metrics["successes"].sum())
            bar.update(CHUNK * PPO.batch)
            recent = metrics["successes"][-1] / max(1, metrics["episodes"][-1])
            bar.set_postfix(episodes=totals["episodes"], success=f"{recent:.2f}")
        bar.close()
    wall = time.perf_counter() - started
    save_policy(config.folder, network, runner.train.params, [describe(p) for p in task.table.primitives], observed)
    (config.folder / "curve.json").write_text(json.dumps(asdict(curve)))
    plot_run(curve, f"{config.name} ({updates * PPO.batch} steps)", config.folder / "curve.png")
    trained = updates * PPO.batch
    summary = {
        "config": {**asdict(config), "out": str(config.out)},
        "hyperparameters": {**asdict(ppo), "training_horizon": TRAINING_HORIZON, "progress_reward": config.shaped,
                            "action_mask": MASKED},
        "environments": PPO.environments,
        "trained_steps": trained,
        "wall_seconds": wall,
        "first_chunk_seconds_with_compile": compile_seconds,
        "steps_per_second": trained / wall,
        "episodes": totals["episodes"],
        "training_successes": totals["successes"],
        f"success_rate_last_{WINDOW}_episodes": curve.success_rate(),
        "first_success_at_step": next((t for t, s in zip(curve.timesteps, curve.successes) if s), None),
        "curve_records": f"every episode of the first {PPO.tracked} of {PPO.environments} environments",
        "instances": task.size,
        "observed_non_fluents": list(observed),
        "versions": {"jax": jax.__version__, "flax": _version("flax"), "optax": _version("optax")},
    }
    (config.folder / "train.json").write_text(json.dumps(summary, indent=2))
    return summary


def _record(curve: Curve, metrics: dict, first_update: int, before: float, after: float) -> None:
    """The finished episodes of the tracked environments, their wall time interpolated within the chunk."""
    done = metrics["tracked_done"]  # (updates, rollout, tracked)
    updates, rollout, _ = done.shape
    for u, t, e in zip(*np.nonzero(done)):
        position = (u * rollout + t + 1) / (updates * rollout)
        curve.timesteps.append(int(((first_update + u) * rollout + t + 1) * PPO.environments))
        curve.lengths.append(int(metrics["tracked_length"][u, t, e]))
        curve.successes.append(bool(metrics["tracked_goal"][u, t, e]))
        curve.wall_seconds.append(float(before + position * (after - before)))


def _version(name: str) -> str:
    import importlib.metadata

    return importlib.metadata.version(name)
