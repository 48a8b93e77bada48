"""Runs a list of specs over worker processes, appending each finished run to a results file."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

from tqdm import tqdm

from tamp_mj import interrupts
from tamp_mj.errors import RunsLost
from tamp_mj.experiments.records import append_record, pending, repair
from tamp_mj.experiments.workers import Death, run_in_workers

RunFunction = Callable[[Mapping[str, Any]], dict[str, Any]]


def _guarded(job: tuple[RunFunction, dict[str, Any]]) -> dict[str, Any]:
    run, spec = job
    start = time.perf_counter()
    try:
        result = run(spec)
    except Exception as error:  # one failed run must not stop a sweep; its error is recorded
        interrupts.raise_hidden(error)
        result = {"error": f"{type(error).__name__}: {error}"}
    return {"spec": spec, "result": result, "wall_seconds": time.perf_counter() - start}


def run_sweep(
    run: RunFunction, specs: Iterable[Mapping[str, Any]], path: Path, processes: int = 2,
    backend: str = "pool", address: str | None = None,
) -> int:
    """Runs the specs not yet in `path` (in `processes` workers; 1 runs inline) and returns how many ran.

    A run whose worker process dies (the out-of-memory killer, say) is reported when it happens and
    not recorded, so the next sweep retries it; the others go on, and RunsLost names the dead ones at the end.
    backend 'ray' runs them as Ray tasks instead (on the cluster at `address`, else a local Ray)."""
    cut = repair(path)
    if cut:
        print(f"{path}: removed a cut-off last line ({cut} bytes) left by an interrupted sweep", file=sys.stderr)
    todo = pending(specs, path)
    if not todo:
        return 0
    if backend == "ray":
        from tamp_mj.experiments.ray_backend import run_on_ray

        return run_on_ray(run, todo, path, processes, address)
    jobs = [(run, spec) for spec in todo]
    died: list[Death] = []
    bar = tqdm(total=len(jobs), desc=path.stem, file=sys.stderr)

    def recorded(record: dict[str, Any]) -> None:
        append_record(path, record)
        bar.update()

    def lost(death: Death) -> None:
        died.append(death)
        report_death(path, death, bar)

    try:
        if processes <= 1:
            for job in jobs:
                recorded(_guarded(job))
        else:
            run_in_workers(_guarded, jobs, processes, recorded, lost)
    finally:
        bar.close()
    if died:
        raise runs_lost(path, len(jobs), died)
    return len(jobs)


def report_death(path: Path, death: Death, bar: tqdm) -> None:
    """Says, when it happens, which run died and how; it is not recorded, so the next sweep retries it."""
    bar.write(f"{path.stem}: run {json.dumps(death.job[1], sort_keys=True)} died ({death.cause}); "
              "not recorded, the next sweep retries it", file=sys.stderr)


def runs_lost(path: Path, ran: int, died: list[Death]) -> RunsLost:
    """The error that ends a sweep of `ran` runs of which `died` were lost, naming each lost spec."""
    specs_text = "; ".join(json.dumps(d.job[1], sort_keys=True) for d in died)
    return RunsLost(path, ran - len(died), f"{len(died)} runs died with their worker: {specs_text}")
