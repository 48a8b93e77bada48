"""A trained PPO-jax policy saved beside its run, loaded for evaluation with Stable-Baselines3's predict()."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import flax.serialization
import jax
import jax.numpy as jnp
import numpy as np

from tamp_mj.errors import UsageError
from tamp_mj.rl.jax.network import ActorCritic

MODEL = "model.msgpack"
POLICY = "policy.json"


def save_policy(folder: Path, network: ActorCritic, params: Any, primitives: list[str]) -> None:
    """The network's weights (flax msgpack) and what rebuilds it (policy.json)."""
    (folder / MODEL).write_bytes(flax.serialization.to_bytes(params))
    spec = {"actions": network.actions, "low": list(network.low), "high": list(network.high),
            "hidden": list(network.hidden), "primitives": primitives}
    (folder / POLICY).write_text(json.dumps(spec, indent=2))


class JaxPolicy:
    """The greedy (or sampled) primitive of a saved network, for tamp_mj.rl.evaluate's rollouts."""

    def __init__(self, network: ActorCritic, params: Any) -> None:
        self.network = network
        self.params = params
        self._logits = jax.jit(lambda p, obs: network.apply(p, obs)[0])

    @classmethod
    def load(cls, folder: Path) -> "JaxPolicy":
        """The policy saved in a run's folder; UsageError if it holds none."""
        if not (folder / MODEL).is_file() or not (folder / POLICY).is_file():
            raise UsageError("model", f"{folder / MODEL}: no such file; train this run first")
        spec = json.loads((folder / POLICY).read_text())
        network = ActorCritic(spec["actions"], tuple(spec["low"]), tuple(spec["high"]), tuple(spec["hidden"]))
        template = network.init(jax.random.PRNGKey(0), jnp.zeros((1, len(spec["low"])), jnp.float32))
        return cls(network, flax.serialization.from_bytes(template, (folder / MODEL).read_bytes()))

    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple[int, None]:
        """The most likely primitive (as SB3's predict returns it); sampling is not offered."""
        if not deterministic:
            raise UsageError("deterministic", "only the greedy policy is evaluated")
        logits = self._logits(self.params, jnp.asarray(observation, jnp.float32)[None])
        return int(np.argmax(np.asarray(logits)[0])), None
