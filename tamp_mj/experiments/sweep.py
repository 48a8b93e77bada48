"""Runs a list of specs over worker processes, appending each finished run to a results file."""

from __future__ import annotations

import multiprocessing
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

from tqdm import tqdm

from tamp_mj.experiments.records import append_record, pending

RunFunction = Callable[[Mapping[str, Any]], dict[str, Any]]


def _guarded(job: tuple[RunFunction, dict[str, Any]]) -> dict[str, Any]:
    run, spec = job
    start = time.perf_counter()
    try:
        result = run(spec)
    except Exception as error:  # one failed run must not stop a sweep; its error is recorded
        result = {"error": f"{type(error).__name__}: {error}"}
    return {"spec": spec, "result": result, "wall_seconds": time.perf_counter() - start}


def run_sweep(
    run: RunFunction, specs: Iterable[Mapping[str, Any]], path: Path, processes: int = 2,
    backend: str = "pool", address: str | None = None,
) -> int:
    """Runs the specs not yet in `path` (in `processes` workers; 1 runs inline) and returns how many ran.

    backend 'ray' runs them as Ray tasks instead (on the cluster at `address`, else a local Ray)."""
    todo = pending(specs, path)
    if not todo:
        return 0
    if backend == "ray":
        from tamp_mj.experiments.ray_backend import run_on_ray

        return run_on_ray(run, todo, path, processes, address)
    jobs = [(run, spec) for spec in todo]
    bar = tqdm(total=len(jobs), desc=path.stem, file=sys.stderr)
    if processes <= 1:
        for job in jobs:
            append_record(path, _guarded(job))
            bar.update()
    else:
        # spawn: JAX is not fork-safe once it has started its thread pools.
        context = multiprocessing.get_context("spawn")
        with context.Pool(processes, maxtasksperchild=None) as pool:
            for record in pool.imap_unordered(_guarded, jobs):
                append_record(path, record)
                bar.update()
    bar.close()
    return len(jobs)
