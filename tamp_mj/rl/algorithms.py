"""The learners: Stable-Baselines3's PPO and DQN, both of which take the Discrete space of single primitives."""

from __future__ import annotations

import importlib
from typing import Any

from tamp_mj.errors import UsageError

HYPERPARAMETERS: dict[str, dict[str, Any]] = {
    # Four environments of 512 steps make SB3's usual 2048-step rollout; a little entropy keeps the
    # policy exploring until the sparse goal (or the shaping) has been seen.
    "ppo": {"n_steps": 512, "batch_size": 256, "n_epochs": 10, "gamma": 0.99, "ent_coef": 0.01, "learning_rate": 3e-4},
    # Exploration decays over the first 30 % of the steps; the replay buffer holds the whole of a short run.
    "dqn": {
        "buffer_size": 100_000, "learning_starts": 2_000, "batch_size": 64, "gamma": 0.99, "train_freq": 4,
        "target_update_interval": 2_000, "exploration_fraction": 0.3, "exploration_final_eps": 0.05, "learning_rate": 3e-4,
    },
}

ENVIRONMENTS_PER_LEARNER = {"ppo": 4, "dqn": 1}

INSTALL = ("install a CPU build of torch first (pip install torch --index-url https://download.pytorch.org/whl/cpu; "
           "a plain torch from PyPI is a CUDA build of several GB), then pip install -e '.[rl]'")
"""How to get the rl extra, as the README says: the CPU torch before the extra."""


def learner_class(algo: str) -> type:
    """The Stable-Baselines3 class of `algo`; UsageError if it is unknown or the rl extra is not installed."""
    if algo not in HYPERPARAMETERS:
        raise UsageError("algo", f"must be one of {', '.join(HYPERPARAMETERS)}, got {algo!r}")
    try:
        module = importlib.import_module("stable_baselines3")
    except ModuleNotFoundError as error:
        raise UsageError("algo", f"{algo} needs the rl extra ({error.name} is missing): {INSTALL}") from None
    return getattr(module, algo.upper())
