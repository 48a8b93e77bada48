"""Runs a sweep's pending specs as Ray tasks, on a cluster or a local Ray, appending the same records as the process pool."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from types import ModuleType
from typing import Any, Mapping, Sequence

from tqdm import tqdm

from tamp_mj.errors import UsageError
from tamp_mj.experiments.records import append_record
from tamp_mj.experiments.sweep import RunFunction, _guarded, report_death, runs_lost
from tamp_mj.experiments.workers import Death


def run_on_ray(run: RunFunction, todo: Sequence[Mapping[str, Any]], path: Path, processes: int, address: str | None) -> int:
    """Runs every spec of `todo` as one Ray task; each finished run is appended as it arrives. Returns how many ran.

    A task that Ray loses (its worker crashed, its node died) is reported and not recorded, and
    RunsLost names the lost runs at the end, as with the process pool.

    Without an address a local Ray is started with `processes` CPUs, its workers importing what this
    process imports; with one, tamp_mj must be installed on the cluster's nodes."""
    ray = require_ray()
    died: list[Death] = []
    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            # Local workers find the modules this process found (a worktree, tests) on the same path.
            env = {"PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
            ray.init(num_cpus=max(1, processes), include_dashboard=False, log_to_driver=False,
                     runtime_env={"env_vars": env})
    try:
        # No retries: a crashed run is reported and left for the next sweep, as the process pool does.
        task = ray.remote(num_cpus=1, max_retries=0)(_guarded)
        pending = {task.remote((run, dict(spec))): spec for spec in todo}
        bar = tqdm(total=len(pending), desc=f"{path.stem} (ray)", file=sys.stderr)
        try:
            while pending:
                (finished,), _ = ray.wait(list(pending), num_returns=1)
                spec = pending.pop(finished)
                try:
                    record = ray.get(finished)
                except ray.exceptions.RayError as error:  # the worker or its node died, or Ray lost the task
                    died.append(Death((run, spec), None, f"Ray lost it: {type(error).__name__}: {_first_line(error)}"))
                    report_death(path, died[-1], bar)
                    continue
                append_record(path, record)
                bar.update()
        finally:
            bar.close()
    finally:
        if started:
            ray.shutdown()
    if died:
        raise runs_lost(path, len(todo), died)
    return len(todo)


def require_ray() -> ModuleType:
    """The ray module; UsageError('--backend') if the ray extra is not installed."""
    try:
        import ray
    except ImportError:
        raise UsageError("--backend", "ray is not installed; pip install -e '.[ray]'") from None
    return ray


def _first_line(error: Exception) -> str:
    """The first non-empty line of an error's message: Ray's messages run over many lines."""
    return next((line.strip() for line in str(error).splitlines() if line.strip()), "")
