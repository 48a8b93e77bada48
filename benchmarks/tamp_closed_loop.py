"""jaxplan closed loop in the stochastic domain (replan=1, pyRDDLGym's noisy simulator): goals reached per instance.

    python benchmarks/tamp_closed_loop.py [--instances 0,1,2,3] [--crowded 5] [--episodes 20] [KEY=VALUE ...]

Each paper instance, and `--crowded` generated instances of 4 shelves x 8 cans (seeds 0..N-1),
gets `--episodes` episodes (noise seeds 0..N-1), all in this one process. KEY=VALUE pairs are
jaxplan options.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tamp_mj import load_problem  # noqa: E402
from tamp_mj.experiments.closed_loop import play, summary  # noqa: E402
from tamp_mj.generator import GeneratorSpec, generate_instance  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", default="0,1,2,3")
    parser.add_argument("--crowded", type=int, default=5)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("options", nargs="*", help="jaxplan options, KEY=VALUE")
    args = parser.parse_args()
    options = dict(pair.split("=", 1) for pair in args.options)
    folder = Path(tempfile.mkdtemp())
    instances = [(name, name) for name in args.instances.split(",") if name]
    instances += [(f"4x8 seed {seed}", str(generate_instance(seed, folder / f"g{seed}.rddl",
                                                              GeneratorSpec(n_shelves=4, n_cans=8))))
                  for seed in range(args.crowded)]
    print(f"| instance | goal reached (of {args.episodes} episodes) | steps, median | plan calls, median "
          "| planning s per episode, median |")
    print("|---|---|---|---|---|")
    for name, instance in instances:
        problem = load_problem(int(instance) if instance.isdigit() else instance, "stochastic")
        runs = [summary(problem, play(problem, {"planner": "jaxplan", "seed": seed, "replan": 1, **options}))
                for seed in range(args.episodes)]
        reached = [r for r in runs if r["success"]]
        print(f"| {name} | {len(reached)}/{len(runs)} | {statistics.median(r['steps'] for r in runs):g} "
              f"| {statistics.median(r['plans'] for r in runs):g} "
              f"| {statistics.median(r['planning_seconds'] for r in runs):.1f} |", flush=True)


if __name__ == "__main__":
    main()
