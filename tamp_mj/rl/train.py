"""Training a learner on the symbolic environment: a progress bar, the saved model, the learning curve and a JSON summary."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym

import tamp_mj.envs  # noqa: F401  (registers the environments)
from tamp_mj.problem import load_problem
from tamp_mj.rl.algorithms import ENVIRONMENTS_PER_LEARNER, HYPERPARAMETERS, learner_class
from tamp_mj.rl.curves import WINDOW, Curve, plot_run
from tamp_mj.rl.primitives import PrimitiveActions
from tamp_mj.rl.run_folder import run_folder


@dataclass(frozen=True)
class RunConfig:
    """One training run: what it learns on, with which learner, for how long, and where it writes."""

    instance: str = "2"
    domain: str = "deterministic"
    algo: str = "ppo"
    steps: int = 200_000
    shaped: float = 1.0
    seed: int = 0
    out: Path = Path("runs/rl")
    entropy: float = 0.01
    """PPO-jax's entropy coefficient (the SB3 learners keep HYPERPARAMETERS')."""

    @property
    def name(self) -> str:
        """The run's folder name: instance, domain, learner, seed."""
        instance = self.instance if self.instance.isdigit() else Path(self.instance).stem
        domain = self.domain if "/" not in self.domain else Path(self.domain).stem
        return f"instance{instance}_{domain}_{self.algo}_seed{self.seed}"

    @property
    def folder(self) -> Path:
        """Where the run's model, curve and summaries go."""
        return self.out / self.name


def make_env(instance: str, domain: str, shaped: float = 0.0, physics: bool = False, render_mode: str | None = None) -> gym.Env:
    """An environment with the Discrete space of single primitives that the learners take."""
    env_id = "tamp_mj/CanStoragePhysics-v0" if physics else "tamp_mj/CanStorage-v0"
    env = gym.make(env_id, instance=instance, domain=domain, booleans="discrete", shaped_reward=shaped, render_mode=render_mode)
    return PrimitiveActions(env)


def _callback(total: int, curve: Curve):
    """A Stable-Baselines3 callback that fills `curve` and draws a progress bar (built here: SB3 is optional)."""
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm import tqdm

    class CurveCallback(BaseCallback):
        def _on_training_start(self) -> None:
            self.started = time.perf_counter()
            self.bar = tqdm(total=total, desc="training", unit="step", file=sys.stderr, mininterval=2.0)

        def _on_step(self) -> bool:
            for info, done in zip(self.locals["infos"], self.locals["dones"]):
                if done:
                    curve.timesteps.append(int(self.num_timesteps))
                    curve.lengths.append(int(info["step"]))
                    curve.successes.append(bool(info.get("goal_reached", False)))
                    curve.wall_seconds.append(time.perf_counter() - self.started)
            self.bar.update(self.training_env.num_envs)
            if curve.successes and self.n_calls % 500 == 0:
                self.bar.set_postfix(episodes=len(curve.successes), success=f"{curve.success_rate():.2f}")
            return True

        def _on_training_end(self) -> None:
            self.bar.close()

    return CurveCallback()


def _forget_evaluation(config: RunConfig) -> None:
    """Removes the run's evaluation.json, which describes the model a new training replaces (only if `evaluate` wrote it)."""
    path = config.folder / "evaluation.json"
    try:
        written = json.loads(path.read_text()).get("run") == config.name
    except (OSError, ValueError, AttributeError):
        return
    if written:
        path.unlink()


def train(config: RunConfig) -> dict[str, Any]:
    """Trains, saves model.zip, curve.json, curve.png and train.json into the run's folder; returns the summary."""
    if config.algo == "ppo-jax":
        from tamp_mj.rl.jax.train import train as train_jax

        summary = train_jax(config)
        _forget_evaluation(config)
        return summary
    learner = learner_class(config.algo)
    load_problem(config.instance, config.domain)  # bad input is refused before any folder is made
    import stable_baselines3
    import torch
    from stable_baselines3.common.env_util import make_vec_env

    # Small networks gain nothing from threads, and the machine is shared.
    torch.set_num_threads(1)
    with run_folder(config.folder):  # Ctrl-C included: a training that saved nothing leaves no folder behind
        envs = make_vec_env(
            lambda: make_env(config.instance, config.domain, config.shaped),
            n_envs=ENVIRONMENTS_PER_LEARNER[config.algo], seed=config.seed,
        )
        model = learner("MlpPolicy", envs, seed=config.seed, verbose=0, **HYPERPARAMETERS[config.algo])
        curve = Curve()
        started = time.perf_counter()
        model.learn(total_timesteps=config.steps, callback=_callback(config.steps, curve))
    wall = time.perf_counter() - started
    _forget_evaluation(config)
    model.save(config.folder / "model.zip")
    (config.folder / "curve.json").write_text(json.dumps(asdict(curve)))
    plot_run(curve, f"{config.name} ({config.steps} steps)", config.folder / "curve.png")
    summary = {
        "config": {**asdict(config), "out": str(config.out)},
        "hyperparameters": HYPERPARAMETERS[config.algo],
        "environments": ENVIRONMENTS_PER_LEARNER[config.algo],
        # PPO rounds the budget up to whole rollouts (4 x 512 steps).
        "trained_steps": int(model.num_timesteps),
        "wall_seconds": wall,
        "steps_per_second": model.num_timesteps / wall,
        "episodes": len(curve.successes),
        "training_successes": int(sum(curve.successes)),
        f"success_rate_last_{WINDOW}_episodes": curve.success_rate(),
        "first_success_at_step": next((t for t, s in zip(curve.timesteps, curve.successes) if s), None),
        "versions": {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__},
    }
    (config.folder / "train.json").write_text(json.dumps(summary, indent=2))
    envs.close()
    return summary
