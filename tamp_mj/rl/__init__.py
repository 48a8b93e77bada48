"""A reinforcement-learning baseline on the Gymnasium environments: Stable-Baselines3 PPO and DQN over single primitives.

`python -m tamp_mj.rl train instance=2 algo=ppo steps=300000`, then `... evaluate instance=2 algo=ppo`
and `... report`; needs the `rl` extra (a CPU build of torch first, then `pip install -e ".[rl]"`: the
README's Install). `algo=ppo-jax` trains PPO in pure JAX on the functional environment instead
(tamp_mj.rl.jax, no torch). Details and results: docs/rl.md.
"""
