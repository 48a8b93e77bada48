"""jaxplan beside the reference planner, class by class, with a random-plan row: solved, plan length, planning time.

    python benchmarks/tamp_vs_reference.py run [--classes paper,acceptance,...] [--seeds 20] [--space-seeds 3]
                                               [--time-limit 30] [--out runs/tamp_vs_reference.jsonl] [KEY=VALUE ...]
    python benchmarks/tamp_vs_reference.py table [--out runs/tamp_vs_reference.jsonl]

Classes: `paper` (instances 0-3), `acceptance` (the 20 generated instances of
tamp_acceptance.py), `space` (`--space-seeds` instances of each region of
tamp_mj.generator.SPACE), `tight` (tests/data/tight_3x3.rddl), and `--seeds` seeds of the
generator's `4x8`, `4x10`, `6x12` and `4x16` (16 cans). Each class runs in a process of its own,
so the first instance of a class pays for tracing and compiling (cold: the process is new, the
persistent JAX cache is as it is); the warm medians leave it out. A class of one instance (`tight`)
is planned once by each planner first, jaxplan's run its cold figure, then REPEATS times more: its
seconds are the medians of those runs (each run's are kept in the record). Every plan is judged in
pyRDDLGym. KEY=VALUE pairs are jaxplan options (time_limit is set by --time-limit).

The random row: 10 open-loop plans of 200 steps per instance from the `random` planner (one
random primitive a step in these sequential instances), run in pyRDDLGym as every other plan is.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REPEATS = 5
"""Warm runs of each planner on a class of one instance: one run's time is one sample of a shared machine's noise."""
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

CLASSES = ("paper", "acceptance", "space", "tight", "4x8", "4x10", "6x12", "4x16")
RANDOM_PLANS = 10


def instances(name: str, folder: Path, seeds: int, space_seeds: int) -> list[str]:
    """The instance files (or paper numbers) of one class, written to `folder` where generated."""
    from tamp_mj.generator import SPACE, GeneratorSpec, generate_instance

    folder.mkdir(parents=True, exist_ok=True)
    if name == "paper":
        return ["0", "1", "2", "3"]
    if name == "acceptance":
        from tamp_acceptance import generated_instances

        return [str(p) for p in generated_instances(folder, 20)]
    if name == "space":
        return [str(generate_instance(seed, folder / f"space{r}_{seed}.rddl", spec))
                for r, spec in enumerate(SPACE.values()) for seed in range(space_seeds)]
    if name == "tight":
        return [str(ROOT / "tests" / "data" / "tight_3x3.rddl")]
    shelves, cans = (int(n) for n in name.split("x"))
    return [str(generate_instance(seed, folder / f"g{name}_{seed}.rddl", GeneratorSpec(n_shelves=shelves, n_cans=cans)))
            for seed in range(seeds)]


def random_solved(problem, index: int) -> int:
    """How many of RANDOM_PLANS random plans reach the goal, open loop (see the module's docstring)."""
    from tamp_mj.planners.random_plan import plan_random

    return sum(plan_random(problem, None, RANDOM_PLANS * index + seed).info["success"] for seed in range(RANDOM_PLANS))


def gradient_spent(info: dict) -> dict:
    """What the move proposer's gradient stage cost in one plan call: iterations, seconds, moves it found."""
    proposer = info.get("proposer", {})
    iterations = proposer.get("gradient_iterations", 0)
    return {"iterations": iterations, "seconds": iterations * proposer.get("seconds_per_gradient_iteration", 0.0),
            "found": proposer.get("by_gradient", 0)}


def judged_reference(problem, actions) -> bool:
    """Whether the reference plan earns the goal reward in pyRDDLGym."""
    from tamp_mj import Simulator

    simulator = Simulator(problem)
    return any(simulator.step(action).reward > 0 for action in actions)


def _reference_record(reference, problem) -> dict:
    """One run of the reference planner: solved (judged in pyRDDLGym), steps, seconds (the verdict included)."""
    from tamp_mj.errors import TampError

    started = time.perf_counter()
    try:
        result = reference(problem, None, 0, {})
        return {"solved": judged_reference(problem, result.actions), "steps": len(result.actions),
                "seconds": time.perf_counter() - started}
    except TampError as error:
        return {"solved": False, "seconds": time.perf_counter() - started, "error": str(error)}


def _jaxplan_record(jaxplan, problem, options: dict) -> dict:
    """One run of jaxplan: solved, steps, seconds, and where its search, moves and gradient went."""
    from tamp_mj.errors import TampError

    started = time.perf_counter()
    try:
        info = jaxplan(problem, None, 0, dict(options)).info
        return {"solved": bool(info["success"]), "steps": info["steps"], "seconds": time.perf_counter() - started,
                "search": info.get("search", {}), "origins": info.get("moves_by_origin", {}),
                "gradient": gradient_spent(info), "compile_seconds": info.get("compile_seconds", 0.0)}
    except TampError as error:
        failed = getattr(error, "info", {})
        return {"solved": False, "seconds": time.perf_counter() - started, "error": str(error),
                "search": failed.get("search", {}), "gradient": gradient_spent(failed)}


def _timed(runs: int, plan) -> dict:
    """The first of `runs` records of `plan()`, its seconds the median of all (each run's steps and seconds kept when several)."""
    records = [plan() for _ in range(runs)]
    if runs == 1:
        return records[0]
    return {**records[0], "seconds": statistics.median(r["seconds"] for r in records),
            "runs": [{"seconds": r["seconds"], "steps": r.get("steps"), "solved": r["solved"]} for r in records]}


def worker(args) -> None:
    """One class in this process: each instance planned by both planners, one JSON line each."""
    from tamp_mj import load_problem
    from tamp_mj.planners import get_planner

    options = {"progress": False, "time_limit": args.time_limit}
    options.update(dict(pair.split("=", 1) for pair in args.options))
    reference, jaxplan = get_planner("reference"), get_planner("jaxplan")
    paths = instances(args.worker, Path(args.folder), args.seeds, args.space_seeds)
    cold = None
    if len(paths) == 1:
        # A class of one instance has no warm instance to measure: plan it once first with each planner (the
        # reference's first call pays for its imports too), and report jaxplan's first run as the cold one.
        reference(load_problem(paths[0]), None, 0, {})
        started = time.perf_counter()
        jaxplan(load_problem(paths[0]), None, 0, dict(options))
        cold = time.perf_counter() - started
    with open(args.out, "a") as out:
        for index, instance in enumerate(paths):
            problem = load_problem(int(instance) if instance.isdigit() else instance)
            record = {"class": args.worker, "index": index, "instance": Path(instance).name, "options": options}
            runs = REPEATS if cold is not None else 1
            record["reference"] = _timed(runs, lambda: _reference_record(reference, problem))
            record["jaxplan"] = _timed(runs, lambda: _jaxplan_record(jaxplan, problem, options))
            if cold is not None:
                record["jaxplan"]["cold_seconds"] = cold
            record["random"] = {"solved": random_solved(problem, index), "plans": RANDOM_PLANS}
            out.write(json.dumps(record) + "\n")
            out.flush()
            print(f"{args.worker} {record['instance']}: reference {record['reference'].get('steps')} "
                  f"jaxplan {record['jaxplan'].get('steps')} in {record['jaxplan']['seconds']:.1f} s", file=sys.stderr)


def run(args) -> None:
    """Every class asked for, each in a fresh process."""
    for name in args.classes.split(","):
        if name not in CLASSES:
            sys.exit(f"error: classes: unknown class {name!r}; choose from {', '.join(CLASSES)}")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    for name in args.classes.split(","):
        # The options right after the class: argparse takes a subcommand's positionals in one run.
        command = [sys.executable, __file__, "worker", name, *args.options, "--out", args.out, "--folder", args.folder,
                   "--seeds", str(args.seeds), "--space-seeds", str(args.space_seeds),
                   "--time-limit", str(args.time_limit)]
        subprocess.run(command, check=True, cwd=ROOT)
    table(args)


def _median(values) -> str:
    values = list(values)
    return f"{statistics.median(values):.2f}" if values else "-"


def _gradient_share(rows) -> str:
    """The gradient stage's seconds as a share of jaxplan's, over a class, and the moves it found ('-': not recorded)."""
    spent = [r["jaxplan"]["gradient"] for r in rows if "gradient" in r["jaxplan"]]
    if not spent:
        return "-"
    total = sum(r["jaxplan"]["seconds"] for r in rows if "gradient" in r["jaxplan"])
    share = sum(g["seconds"] for g in spent) / total if total else 0.0
    return f"{100 * share:.0f} % ({sum(g['found'] for g in spent)})"


def table(args) -> None:
    """The per-class table of the records in --out."""
    records = [json.loads(line) for line in Path(args.out).read_text().splitlines() if line.strip()]
    print("| class | instances | solved: reference | solved: jaxplan | solved by the reference, not by jaxplan "
          "| jaxplan no longer than the reference | plan length ratio, median | planning time ratio, median (warm) "
          "| jaxplan s, median (warm) | reference s, median | jaxplan s, first instance (cold process) "
          "| final moves: sampling / snapping / gradient | gradient: share of jaxplan s (moves it found) "
          "| random plans solving (of 10 per instance) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in CLASSES:
        rows = [r for r in records if r["class"] == name]
        if not rows:
            continue
        both = [r for r in rows if r["reference"]["solved"] and r["jaxplan"]["solved"]]
        missed = sum(r["reference"]["solved"] and not r["jaxplan"]["solved"] for r in rows)
        shorter = sum(r["jaxplan"]["steps"] <= r["reference"]["steps"] for r in both)
        # A class of one instance was planned first in its process, that run reported as its cold figure.
        warm = [r for r in rows if r["index"] > 0] or rows
        warm_both = [r for r in warm if r in both]
        origins = {k: sum(r["jaxplan"].get("origins", {}).get(k, 0) for r in rows) for k in ("sampling", "snapping", "gradient")}
        first = min(rows, key=lambda r: r["index"])
        random_ok = sum(r["random"]["solved"] for r in rows)
        gradient = _gradient_share(rows)
        print(f"| {name} | {len(rows)} | {sum(r['reference']['solved'] for r in rows)} "
              f"| {sum(r['jaxplan']['solved'] for r in rows)} | {missed} | {shorter}/{len(both)} "
              f"| {_median(r['jaxplan']['steps'] / r['reference']['steps'] for r in both)} "
              f"| {_median(r['jaxplan']['seconds'] / r['reference']['seconds'] for r in warm_both)} "
              f"| {_median(r['jaxplan']['seconds'] for r in warm)} | {_median(r['reference']['seconds'] for r in rows)} "
              f"| {first['jaxplan'].get('cold_seconds', first['jaxplan']['seconds']):.1f} | {origins['sampling']} / {origins['snapping']} / {origins['gradient']} "
              f"| {gradient} | {random_ok}/{RANDOM_PLANS * len(rows)} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    for name in ("run", "table", "worker"):
        sub = commands.add_parser(name)
        if name == "worker":
            sub.add_argument("worker", choices=CLASSES)
        sub.add_argument("--out", default="runs/tamp_vs_reference.jsonl")
        if name != "table":
            sub.add_argument("--classes", default=",".join(CLASSES))
            sub.add_argument("--folder", default="runs/tamp_vs_reference")
            sub.add_argument("--seeds", type=int, default=20)
            sub.add_argument("--space-seeds", type=int, default=3)
            sub.add_argument("--time-limit", type=float, default=30.0)
            sub.add_argument("options", nargs="*", help="jaxplan options, KEY=VALUE")
    args = parser.parse_args()
    {"run": run, "table": table, "worker": worker}[args.command](args)


if __name__ == "__main__":
    main()
