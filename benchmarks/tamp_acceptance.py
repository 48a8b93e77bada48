"""The acceptance measurements of the 'jaxplan' planner (issue 9), resumable, one JSON line per run.

    python benchmarks/tamp_acceptance.py deterministic --out runs/tamp_deterministic.jsonl
        instances 0-3 and 20 generated ones (2-4 shelves, 2-6 cans), 5 seeds each, executed
        in MuJoCo (tamp_mj.run's pipeline, render=false); the reference plan's length beside.
    python benchmarks/tamp_acceptance.py stochastic --out runs/tamp_stochastic.jsonl
        20 closed-loop episodes (replan=1) per instance 0-3 in pyRDDLGym's stochastic simulator,
        and --physics N of them per instance in MuJoCo.
    python benchmarks/tamp_acceptance.py table runs/tamp_deterministic.jsonl runs/tamp_stochastic.jsonl
        the tables of the results (markdown).

Planner options go after `--`: `... deterministic --out f.jsonl -- iterations=0 domain_heuristic=false`.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

GENERATED_SEED = 2024  # the same generated instances as tests/test_reference_planner.py


def generated_instances(folder: Path, count: int) -> list[Path]:
    """The first `count` generated instances of the reference planner's test, written to `folder`."""
    from tamp_mj.generator import GeneratorSpec, generate_instance

    rng = np.random.default_rng(GENERATED_SEED)
    specs = [(seed, int(rng.integers(2, 5)), int(rng.integers(2, 7))) for seed in range(50)][:count]
    folder.mkdir(parents=True, exist_ok=True)
    return [generate_instance(seed, folder / f"gen{seed:02d}_{s}s{c}c.rddl", GeneratorSpec(n_shelves=s, n_cans=c))
            for seed, s, c in specs]


def _done(path: Path) -> set[str]:
    if not path.is_file():
        return set()
    return {json.loads(line)["key"] for line in path.read_text().splitlines() if line.strip()}


def _append(path: Path, record: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as handle:
        handle.write(json.dumps(record, default=str) + "\n")


def _options(pairs: list[str]) -> dict:
    """key=value pairs as given: the planner's option schema types and checks them."""
    return dict(p.split("=", 1) for p in pairs)


def _physics(instance: str, domain: str, seed: int, replan: int | None, options: dict) -> dict:
    """One tamp_mj.run execution without rendering: goal in physics, steps, planning time, the first plan's details."""
    from tamp_mj.run import Options, execute

    with tempfile.TemporaryDirectory() as out:
        # The gantry, as when this benchmark's tables were measured (the command line's default is now the Jaco).
        opts = Options(instance=instance, domain=domain, plan="jaxplan", seed=seed, render=False, out=Path(out), arm="gantry",
                       replan=replan, planner_options={**options, "progress": False, **({"replan": replan} if replan else {})})
        started = time.perf_counter()
        try:
            result = execute(opts, log=lambda *args, **kwargs: None)
        except Exception as error:  # a failed run is a result, recorded with its reason
            return {"success": False, "error": f"{type(error).__name__}: {error}", "wall_seconds": time.perf_counter() - started}
    first = result.plans[0]["info"] if result.plans else {}
    return {
        "success": result.success, "goal_in_physics": result.goal_reached_in_physics, "steps": len(result.records),
        "consistent": sum(r.consistent for r in result.records), "plans": len(result.plans),
        "planning_seconds": result.planning_seconds, "physics_seconds": result.physics_seconds,
        "wall_seconds": time.perf_counter() - started, "stopped_because": result.stopped_because,
        "first_plan": {k: first.get(k) for k in ("time_to_first_plan", "search", "proposer", "jaxplan", "moves_by_origin")},
    }


def deterministic(args) -> None:
    from tamp_mj import load_problem
    from tamp_mj.planners.reference import reference_plan

    options = _options(args.options)
    instances = [str(i) for i in range(4)] + [str(p) for p in generated_instances(Path(args.generated_dir), args.generated)]
    done = _done(args.out)
    for instance in instances:
        reference = len(reference_plan(load_problem(instance)))
        for seed in range(args.seeds):
            key = f"{Path(instance).stem}/{seed}"
            if key in done:
                continue
            result = _physics(instance, "deterministic", seed, None, options)
            _append(args.out, {"key": key, "instance": Path(instance).stem, "seed": seed, "reference_steps": reference,
                               "options": options, **result})
            print(f"{key}: success {result['success']}, {result.get('steps')} steps (reference {reference}), "
                  f"{result['wall_seconds']:.1f} s", file=sys.stderr, flush=True)


def _plans_summary(infos: list[dict]) -> dict:
    """How an episode's plans were made: reused, searched, JaxPlan run and kept."""
    searched = [i for i in infos if not i.get("reused") and "search" in i]
    return {
        "plans_reused": sum(bool(i.get("reused")) for i in infos), "plans_searched": len(searched),
        "jaxplan_ran": sum(i["jaxplan"].get("ran", False) for i in searched),
        "jaxplan_kept": sum(i["jaxplan"].get("kept") == "jaxplan" for i in searched),
        "expanded": sum(i["search"]["expanded"] for i in searched),
        "moves_by_origin": {k: sum(i.get("moves_by_origin", {}).get(k, 0) for i in searched)
                            for k in ("sampling", "gradient", "snapping", "jaxplan")},
    }


def stochastic(args) -> None:
    from tamp_mj.experiments.closed_loop import play, summary
    from tamp_mj.experiments.tasks import problem_for

    options = _options(args.options)
    done = _done(args.out)
    for seed in range(args.seeds):
        for instance in range(4):
            key = f"episode/{instance}/{seed}"
            if key in done:
                continue
            started = time.perf_counter()
            problem = problem_for(instance, "stochastic")
            # Bad options raise here rather than filling the file with failed episodes.
            played = play(problem, {"planner": "jaxplan", "seed": seed, "replan": 1, **options})
            episode = summary(problem, played)
            _append(args.out, {"key": key, "instance": instance, "seed": seed, "options": options, **episode,
                               **_plans_summary([plan.info for plan in played.plans]),
                               "wall_seconds": time.perf_counter() - started})
            print(f"{key}: {episode}", file=sys.stderr, flush=True)
    for seed in range(args.physics):
        for instance in range(4):
            key = f"physics/{instance}/{seed}"
            if key in done:
                continue
            result = _physics(str(instance), "stochastic", seed, 1, options)
            _append(args.out, {"key": key, "instance": instance, "seed": seed, "options": options, **result})
            print(f"{key}: success {result['success']}, {result.get('steps')} steps", file=sys.stderr, flush=True)


def table(args) -> None:
    for path in args.files:
        records = [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]
        if records and "reference_steps" in records[0]:
            print("| instance | goal in physics (seeds) | plan steps, median | reference steps | ratio | planning s, median |")
            print("|---|---|---|---|---|---|")
            for name in dict.fromkeys(r["instance"] for r in records):
                rows = [r for r in records if r["instance"] == name]
                ok = [r for r in rows if r["success"]]
                steps = statistics.median(r["steps"] for r in ok) if ok else float("nan")
                reference = rows[0]["reference_steps"]
                plan = statistics.median(r["planning_seconds"] for r in rows if "planning_seconds" in r)
                print(f"| {name} | {len(ok)}/{len(rows)} | {steps:g} | {reference} | {steps / reference:.2f} | {plan:.1f} |")
        else:
            print("| instance | closed loop, pyRDDLGym (episodes) | steps, median | in MuJoCo (runs) | steps, median |")
            print("|---|---|---|---|---|")
            for instance in range(4):
                episodes = [r for r in records if r["key"].startswith(f"episode/{instance}/")]
                physics = [r for r in records if r["key"].startswith(f"physics/{instance}/")]
                ok_e = [r for r in episodes if r["success"]]
                ok_p = [r for r in physics if r["success"]]
                med_e = statistics.median(r["steps"] for r in ok_e) if ok_e else float("nan")
                med_p = statistics.median(r["steps"] for r in ok_p) if ok_p else float("nan")
                print(f"| {instance} | {len(ok_e)}/{len(episodes)} | {med_e:g} | {len(ok_p)}/{len(physics)} | {med_p:g} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    det = commands.add_parser("deterministic")
    det.add_argument("--out", type=Path, required=True)
    det.add_argument("--seeds", type=int, default=5)
    det.add_argument("--generated", type=int, default=20)
    det.add_argument("--generated-dir", default="runs/generated")
    det.add_argument("options", nargs="*")
    sto = commands.add_parser("stochastic")
    sto.add_argument("--out", type=Path, required=True)
    sto.add_argument("--seeds", type=int, default=20)
    sto.add_argument("--physics", type=int, default=3)
    sto.add_argument("options", nargs="*")
    tab = commands.add_parser("table")
    tab.add_argument("files", nargs="+")
    args = parser.parse_args()
    {"deterministic": deterministic, "stochastic": stochastic, "table": table}[args.command](args)


if __name__ == "__main__":
    main()
