"""Where jaxplan's final moves come from, and what share of its planning time the gradient takes, beyond can_storage's sequential classes.

    python benchmarks/gradient_share.py [--classes test,concurrent,stochastic] [KEY=VALUE ...]

Classes: `test` (the 11 x 11 test domain, tamp_mj.rddl_files.TEST_DOMAIN), `concurrent`
(the paper's instances 0-3 in domain_concurrent.rddl), `stochastic` (instances 0-3 in the
stochastic domain, one open-loop plan each; there the whole-plan JaxPlan stage, a gradient of its
own, runs after the search). One process; the first plan of each class
pays for its compiles, so the table gives the seconds with and without it. The sequential
classes of can_storage are measured by tamp_vs_reference.py (its gradient column).
KEY=VALUE pairs are jaxplan options.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from tamp_vs_reference import gradient_spent  # noqa: E402

from tamp_mj import load_problem  # noqa: E402
from tamp_mj.planners.tamp.planner import plan_task  # noqa: E402
from tamp_mj.planners.tamp.task import Task  # noqa: E402
from tamp_mj.rddl_files import TEST_DOMAIN, TEST_INSTANCE  # noqa: E402

CLASSES = ("test", "concurrent", "stochastic")


def tasks(name: str) -> list[Task]:
    """The tasks of one class."""
    if name == "test":
        return [Task.load(TEST_DOMAIN, TEST_INSTANCE)]
    problems = [load_problem(i, name) for i in range(4)]
    return [Task.from_model(p.model, p.domain_path, p.instance_path) for p in problems]


def row(name: str, options: dict) -> str:
    """One class planned task by task: solved, final moves by origin, gradient seconds against planning seconds."""
    solved, origins, spent, found, total, first, whole = 0, {}, 0.0, 0, 0.0, None, 0.0
    planned = tasks(name)
    for task in planned:
        started = time.perf_counter()
        info = plan_task(task, None, 0, options).info
        seconds = time.perf_counter() - started
        first = seconds if first is None else first
        solved += bool(info["judged"]["success"])
        for origin, count in info.get("moves_by_origin", {}).items():
            origins[origin] = origins.get(origin, 0) + count
        gradient = gradient_spent(info)
        spent, found, total = spent + gradient["seconds"], found + gradient["found"], total + seconds
        stage = info.get("jaxplan", {})
        whole += stage.get("seconds", 0.0) + stage.get("compile_seconds", 0.0)
    count = len(planned)
    shown = ", ".join(f"{k} {v}" for k, v in sorted(origins.items())) or "none"
    return (f"| {name} | {solved}/{count} | {shown} | {found} | {spent:.1f} of {total:.1f} ({100 * spent / total:.0f} %) "
            f"| {whole:.1f} | {first:.1f} |")


def main() -> None:
    """Prints one table row per class."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--classes", default=",".join(CLASSES))
    parser.add_argument("options", nargs="*", help="jaxplan options, KEY=VALUE")
    args = parser.parse_args()
    options = {"progress": False, **dict(pair.split("=", 1) for pair in args.options)}
    print("| class | solved | final moves by origin | moves the gradient found in the search "
          "| gradient s of planning s | whole-plan JaxPlan s (compiles included) | first plan s (compiles) |")
    print("|---|---|---|---|---|---|---|")
    for name in args.classes.split(","):
        if name not in CLASSES:
            sys.exit(f"error: classes: unknown class {name!r}; choose from {', '.join(CLASSES)}")
        print(row(name, options), flush=True)


if __name__ == "__main__":
    main()
