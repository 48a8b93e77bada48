"""PPO in pure JAX on the functional environment (tamp_mj.envs.functional): optax and flax, the whole update jitted."""
