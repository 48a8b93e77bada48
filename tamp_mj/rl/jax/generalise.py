"""Beyond one instance: PPO-jax trained on generated instances of one size, judged on held-out ones beside the reference planner.

    python -m tamp_mj.rl.jax.generalise [--train 200] [--held-out 20] [--shelves 2] [--cans 3] [--steps 20000000] [--out runs/rljax]

Every instance of a pool has the same objects (the compiled step takes its non-fluents and initial
state as arguments), so the pool is one EnvParams with a leading axis and each training episode
plays one instance drawn at random. The policy observes tamp_mj.rl.jax.observation's input: the
environment's vector (every state fluent), the can sizes SIZE_X_c and SIZE_Y_c (the non-fluents the
generator varies), each can's offset from the tip and the action mask.
Held-out instances come from other generator seeds. Writes generalisation.json into the run's folder.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from tamp_mj import interrupts
from tamp_mj.envs.functional import make
from tamp_mj.generator import GeneratorSpec, generate_instance
from tamp_mj.jax_model import model_values
from tamp_mj.planners.reference import reference_plan
from tamp_mj.problem import load_problem
from tamp_mj.rl.jax.policy import JaxPolicy
from tamp_mj.rl.jax.task import LearningTask
from tamp_mj.rl.train import RunConfig
from tamp_mj.simulator import Simulator

OBSERVED = ("SIZE_X_c", "SIZE_Y_c")
HELD_OUT_SEEDS = 1_000_000
"""Held-out instances use generator seeds from here on; training instances use 0, 1, 2, ..."""


def pool_of(env, problems):
    """The problems' non-fluents and initial states stacked into one EnvParams."""
    rows = []
    for problem in problems:
        non_fluents, initial = model_values(problem.model)
        rows.append(env.params_of(non_fluents, initial, problem.horizon))
    return jax.tree_util.tree_map(lambda *x: jnp.stack(x), *rows)


def greedy_success(policy: JaxPolicy, task: LearningTask, pool, horizon: int) -> list[dict]:
    """Each pool instance played once by the greedy policy in the functional environment (symbolic, exact)."""
    results = []
    play, observe = jax.jit(task.env.step_env), jax.jit(task.observation)
    for index in range(int(pool.horizon.shape[0])):
        params = jax.tree_util.tree_map(lambda x: x[index], pool)
        _, state = task.env.reset(jax.random.PRNGKey(0), params)
        for step in range(1, horizon + 1):
            choice, _ = policy.predict_input(observe(state.fluents, params.non_fluents))
            _, state, _, done, info = play(jax.random.PRNGKey(0), state, task.table.action(jnp.asarray(choice)), params)
            if bool(done):
                break
        results.append({"instance": index, "success": bool(info["terminated"]), "steps": step})
    return results


def reference_success(problem) -> dict:
    """Whether the reference planner's plan reaches the goal in pyRDDLGym, and its length."""
    started = time.perf_counter()
    try:
        plan = reference_plan(problem)
    except Exception as error:  # a planner that finds no plan is a failure here, not a crash
        interrupts.raise_hidden(error)
        return {"success": False, "steps": None, "error": str(error), "seconds": time.perf_counter() - started}
    simulator = Simulator(problem)
    reached = any(simulator.step(action).goal_reached for action in plan)
    return {"success": reached, "steps": len(plan), "seconds": time.perf_counter() - started}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--train", type=int, default=200)
    parser.add_argument("--held-out", type=int, default=20)
    parser.add_argument("--shelves", type=int, default=2)
    parser.add_argument("--cans", type=int, default=3)
    parser.add_argument("--steps", type=int, default=20_000_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="runs/rljax")
    args = parser.parse_args(argv)
    from tamp_mj.rl.jax.train import train

    spec = GeneratorSpec(n_shelves=args.shelves, n_cans=args.cans)
    with tempfile.TemporaryDirectory() as folder:
        def problems(seeds):
            return [load_problem(generate_instance(s, Path(folder) / f"gen{s}.rddl", spec)) for s in seeds]

        training = problems(range(args.train))
        held_out = problems(range(HELD_OUT_SEEDS, HELD_OUT_SEEDS + args.held_out))
        env, _ = make(problem=training[0], booleans="discrete")
        config = RunConfig(instance=f"generated_{args.shelves}s{args.cans}c", algo="ppo-jax", steps=args.steps,
                           seed=args.seed, out=Path(args.out))
        summary = train(config, pool=pool_of(env, training), problem=training[0], observed=OBSERVED)
        policy = JaxPolicy.load(config.folder)
        task = LearningTask(env, pool_of(env, held_out), 0.0, training[0].horizon, OBSERVED, policy.network.masked)
        ours = greedy_success(policy, task, task.pool, training[0].horizon)
        theirs = [reference_success(p) for p in held_out]
        seen = greedy_success(policy, task, pool_of(env, training[:args.held_out]), training[0].horizon)
    result = {
        "spec": {"shelves": args.shelves, "cans": args.cans, "training_instances": args.train, "held_out": args.held_out},
        "observation": "every state fluent (the environment's vector), SIZE_X_c and SIZE_Y_c of each can, each can's offset "
                       "from the tip, one mask bit per primitive",
        "training": {k: summary[k] for k in ("trained_steps", "wall_seconds", "steps_per_second")},
        "ppo_jax_held_out_successes": sum(r["success"] for r in ours),
        "ppo_jax_training_instances_successes": sum(r["success"] for r in seen),
        "reference_held_out_successes": sum(r["success"] for r in theirs),
        "ppo_jax_median_steps": float(np.median([r["steps"] for r in ours if r["success"]] or [np.nan])),
        "reference_median_steps": float(np.median([r["steps"] for r in theirs if r["success"]] or [np.nan])),
        "ppo_jax": ours, "reference": theirs,
    }
    (config.folder / "generalisation.json").write_text(json.dumps(result, indent=2))
    print(json.dumps({k: v for k, v in result.items() if k not in ("ppo_jax", "reference")}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
