"""Evaluating a trained policy: seeded episodes in the symbolic and the physics environment, success and steps to goal."""

from __future__ import annotations

import hashlib
import json
import sys
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from tqdm import tqdm

from tamp_mj.errors import UsageError
from tamp_mj.problem import load_problem
from tamp_mj.rl.algorithms import learner_class
from tamp_mj.rl.train import RunConfig, make_env

WORLDS = ("symbolic", "physics")


def rollout(model: Any, env: Any, seed: int) -> dict[str, Any]:
    """One episode with the policy's most likely actions; its outcome, length and mirror verdicts."""
    observation, _ = env.reset(seed=seed)
    started = time.perf_counter()
    steps, consistent, info = 0, 0, {}
    terminated = truncated = False
    while not (terminated or truncated):
        action, _ = model.predict(observation, deterministic=True)
        observation, _, terminated, truncated, info = env.step(action)
        steps += 1
        consistent += bool(info.get("mirror", {}).get("consistent", True))
    return {
        "seed": seed, "success": bool(terminated), "steps": steps, "consistent_steps": consistent,
        "wall_seconds": time.perf_counter() - started, "error": info.get("error"),
    }


def evaluate(config: RunConfig, seeds: int, worlds: Sequence[str], domains: Sequence[str]) -> dict[str, Any]:
    """Runs `seeds` episodes per world and domain with the run's saved model; writes evaluation.json beside it."""
    for world in worlds:
        if world not in WORLDS:
            raise UsageError("worlds", f"must name {' or '.join(WORLDS)}, got {world!r}")
    for domain in dict.fromkeys([config.domain, *domains]):  # a bad instance or domain is its own fault, not a missing model's
        load_problem(config.instance, domain)
    if config.algo == "ppo-jax":
        from tamp_mj.rl.jax.policy import MODEL, JaxPolicy

        path, model = config.folder / MODEL, JaxPolicy.load(config.folder, load_problem(config.instance, config.domain))
    else:
        path = config.folder / "model.zip"
        if not path.is_file():
            raise UsageError("model", f"{path}: no such file; train this run first")
        model = learner_class(config.algo).load(path, device="cpu")
    results: dict[str, Any] = {"run": config.name, "model": str(path), "model_sha256": model_digest(path), "seeds": seeds, "evaluations": []}
    for world in worlds:
        for domain in domains:
            env = make_env(config.instance, domain, physics=world == "physics")
            episodes = [
                rollout(model, env, seed)
                for seed in tqdm(range(seeds), desc=f"{world} {domain}", file=sys.stderr, leave=False)
            ]
            env.close()
            results["evaluations"].append({"world": world, "domain": domain, **summarise(episodes), "episodes": episodes})
    (config.folder / "evaluation.json").write_text(json.dumps(results, indent=2))
    return results


def summarise(episodes: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Successes, the median steps to goal over successful episodes, the mirror's agreement, and wall time."""
    won = [e["steps"] for e in episodes if e["success"]]
    steps = sum(e["steps"] for e in episodes)
    return {
        "successes": len(won),
        "success_rate": len(won) / len(episodes) if episodes else 0.0,
        "median_steps_to_goal": float(np.median(won)) if won else None,
        "consistency_rate": sum(e["consistent_steps"] for e in episodes) / steps if steps else 1.0,
        "wall_seconds_per_episode": float(np.mean([e["wall_seconds"] for e in episodes])) if episodes else 0.0,
        "errors": sorted({e["error"] for e in episodes if e["error"]}),
    }


def table(evaluations: Sequence[dict[str, Any]]) -> str:
    """A markdown table of evaluation summaries, one row per run, world and domain."""
    lines = [
        "| run | world | domain | success | median steps to goal | mirror agreed | s / episode |",
        "|---|---|---|---|---|---|---|",
    ]
    for run in evaluations:
        for e in run["evaluations"]:
            steps = "-" if e["median_steps_to_goal"] is None else f"{e['median_steps_to_goal']:g}"
            mirror = f"{100 * e['consistency_rate']:.1f} %" if e["world"] == "physics" else "-"
            lines.append(
                f"| {run['run']} | {e['world']} | {e['domain']} | {e['successes']}/{run['seeds']} | {steps} | {mirror} | "
                f"{e['wall_seconds_per_episode']:.2f} |"
            )
    return "\n".join(lines)


def model_digest(path: Path) -> str:
    """The SHA-256 of a saved model: an evaluation records it to say which model it describes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load_evaluations(root: Path) -> tuple[list[dict[str, Any]], list[Path]]:
    """Every evaluation.json under `root` that describes the model file beside it, in name order, and the
    paths of those that do not (the run was trained again, or its model is gone)."""
    current, stale = [], []
    for path in sorted(Path(root).glob("*/evaluation.json")):
        try:
            evaluation = json.loads(path.read_text())
        except ValueError:
            evaluation = None
        model = path.parent / Path(str(evaluation.get("model", "model.zip"))).name if isinstance(evaluation, dict) else None
        if model is not None and model.is_file() and evaluation.get("model_sha256") == model_digest(model):
            current.append(evaluation)
        else:
            stale.append(path)
    return current, stale
