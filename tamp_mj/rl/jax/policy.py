"""A trained PPO-jax policy saved beside its run, loaded for evaluation with Stable-Baselines3's predict()."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import flax.serialization
import jax
import jax.numpy as jnp
import numpy as np

from tamp_mj.errors import UsageError
from tamp_mj.rl.jax.network import ActorCritic

if TYPE_CHECKING:
    from tamp_mj.problem import Problem

MODEL = "model.msgpack"
POLICY = "policy.json"


def save_policy(folder: Path, network: ActorCritic, params: Any, primitives: list[str], observed: tuple[str, ...] = ()) -> None:
    """The network's weights (flax msgpack) and what rebuilds it (policy.json)."""
    (folder / MODEL).write_bytes(flax.serialization.to_bytes(params))
    spec = {"actions": network.actions, "low": list(network.low), "high": list(network.high),
            "hidden": list(network.hidden), "masked": network.masked, "observed": list(observed),
            "primitives": primitives}
    (folder / POLICY).write_text(json.dumps(spec, indent=2))


class JaxPolicy:
    """The greedy primitive of a saved network, for tamp_mj.rl.evaluate's rollouts.

    `predict` takes the Gymnasium environments' observation vector and builds the network's input from
    it (tamp_mj.rl.jax.observation: offsets, mask) with the non-fluents of `problem`, the instance
    the policy plays; `predict_input` takes that input directly.
    """

    def __init__(self, network: ActorCritic, params: Any, problem: Problem | None = None,
                 observed: tuple[str, ...] = ()) -> None:
        self.network = network
        self.params = params
        self._logits = jax.jit(lambda p, x: network.apply(p, x)[0])
        self._input = None
        if problem is not None:
            from tamp_mj.envs.functional import make
            from tamp_mj.rl.jax.observation import LearnerObservation
            from tamp_mj.rl.jax.primitives import PrimitiveTable

            env, env_params = make(problem=problem, booleans="discrete")
            seen = LearnerObservation(env, PrimitiveTable(env), observed, network.masked)
            if seen.size != len(network.low):
                raise UsageError("model", f"the policy takes {len(network.low)} inputs, the instance gives {seen.size}")
            nf = env_params.non_fluents
            self._input = jax.jit(lambda obs: seen(seen.fluents(obs.astype(jnp.float64)), nf))

    @classmethod
    def load(cls, folder: Path, problem: Problem | None = None) -> "JaxPolicy":
        """The policy saved in a run's folder, playing `problem`; UsageError if the folder holds none."""
        if not (folder / MODEL).is_file() or not (folder / POLICY).is_file():
            raise UsageError("model", f"{folder / MODEL}: no such file; train this run first")
        spec = json.loads((folder / POLICY).read_text())
        network = ActorCritic(spec["actions"], tuple(spec["low"]), tuple(spec["high"]), tuple(spec["hidden"]),
                              masked=spec.get("masked", False))
        template = network.init(jax.random.PRNGKey(0), jnp.zeros((1, len(spec["low"])), jnp.float32))
        params = flax.serialization.from_bytes(template, (folder / MODEL).read_bytes())
        return cls(network, params, problem, tuple(spec.get("observed", ())))

    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple[int, None]:
        """The most likely primitive for an environment observation (as SB3's predict returns it); sampling is not offered."""
        if not deterministic:
            raise UsageError("deterministic", "only the greedy policy is evaluated")
        if self._input is None:
            raise UsageError("problem", "the policy was loaded without the problem it plays")
        return self.predict_input(self._input(jnp.asarray(observation)))

    def predict_input(self, network_input: jax.Array) -> tuple[int, None]:
        """The most likely primitive for the network's input vector."""
        logits = self._logits(self.params, jnp.asarray(network_input, jnp.float32)[None])
        return int(np.argmax(np.asarray(logits)[0])), None
