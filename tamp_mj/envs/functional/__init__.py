"""The can_storage model as a functional JAX environment with gymnax's interface: jit it, vmap it over thousands.

    from tamp_mj.envs.functional import make
    env, params = make(instance=2, domain="stochastic", booleans="discrete")
    obs, state = env.reset(key, params)
    obs, state, reward, done, info = env.step(key, state, {"moves": moves, "primitive": 3}, params)

Built by pyRDDLGym-jax's exact compiler (tamp_mj.jax_model) from any domain file and instance, in
64-bit (make turns on jax_enable_x64 for the process, as that compiler's use64bit does), with JAX's
persistent compilation cache on (tamp_mj.planners.jaxplan.cache). docs/rl.md.
"""

from __future__ import annotations

from pathlib import Path

from tamp_mj.planners.jaxplan.cache import enable_compilation_cache
from tamp_mj.envs.functional.env import CanStorageFunctional, EnvParams, EnvState
from tamp_mj.problem import Problem, load_problem


def make(instance: int | str | Path = 0, domain: str | Path = "deterministic", booleans: str = "multibinary",
         shaped_reward: float = 0.0, problem: Problem | None = None) -> tuple[CanStorageFunctional, EnvParams]:
    """The functional environment of an instance (0-3 or a path) of a domain (a name or a path), and its default parameters."""
    enable_compilation_cache()
    env = CanStorageFunctional(problem if problem is not None else load_problem(instance, domain), booleans)
    return env, env.default_params(shaped_reward)


__all__ = ["CanStorageFunctional", "EnvParams", "EnvState", "make"]
