"""PPO-jax: it learns a small task, and `python -m tamp_mj.rl train/evaluate algo=ppo-jax` writes and reads a run (no torch)."""

from __future__ import annotations

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tamp_mj.planners.tamp.compiled import float64
from tamp_mj.rl.jax import train as jax_train
from tamp_mj.rl.jax.network import ActorCritic
from tamp_mj.rl.jax.ppo import PPOConfig, make_ppo
from tamp_mj.rl.train import RunConfig


@pytest.fixture(autouse=True)
def x64():
    with float64():
        yield


def test_ppo_learns_to_repeat_the_one_action_that_pays_along_a_chain():
    network = ActorCritic(5, (0.0,), (10.0,))

    def reset(key):
        return jnp.zeros(1, jnp.float32), jnp.zeros((), jnp.int32)

    def step(key, state, action):
        following = jnp.where(action == 3, state + 1, 0)
        done = following >= 10
        following = jnp.where(done, 0, following)
        reward = jnp.where(action == 3, 0.1, 0.0) + jnp.where(done, 1.0, 0.0)
        return following.astype(jnp.float32)[None], following, reward, done, {"terminated": done, "step": following}

    init, chunk = make_ppo(network, reset, step, PPOConfig(environments=64, rollout=32, tracked=4), 30)
    runner = init(jax.random.PRNGKey(0))
    for _ in range(3):
        runner, metrics = chunk(runner)
    logits, _ = network.apply(runner.train.params, jnp.arange(5, dtype=jnp.float32)[:, None])
    assert np.all(np.argmax(np.asarray(logits), axis=-1) == 3)
    assert metrics["entropy"][-1] < metrics["entropy"][0]


def test_a_short_training_run_writes_the_policy_the_curve_and_a_summary_that_evaluate_reads(tmp_path, monkeypatch):
    monkeypatch.setattr(jax_train, "PPO", PPOConfig(environments=32, rollout=16, minibatches=4, tracked=32))
    config = RunConfig(instance="2", algo="ppo-jax", steps=1, out=tmp_path)
    summary = jax_train.train(config)
    folder = config.folder
    for name in ("model.msgpack", "policy.json", "curve.json", "curve.png", "train.json"):
        assert (folder / name).is_file(), name
    assert summary["trained_steps"] == 10 * 32 * 16 and summary["environments"] == 32
    curve = json.loads((folder / "curve.json").read_text())
    assert len(curve["timesteps"]) == len(curve["wall_seconds"]) == summary["episodes"] > 0
    from tamp_mj.rl.evaluate import evaluate

    result = evaluate(config, 2, ["symbolic"], ["deterministic"])
    episodes = result["evaluations"][0]["episodes"]
    assert len(episodes) == 2 and all(e["steps"] >= 1 for e in episodes)
    assert (folder / "evaluation.json").is_file()
