"""Runs a sweep's pending specs as Ray tasks, on a cluster or a local Ray, appending the same records as the process pool."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any, Mapping, Sequence

from tqdm import tqdm

from tamp_mj.errors import UsageError
from tamp_mj.experiments.records import append_record
from tamp_mj.experiments.sweep import RunFunction, _guarded


def run_on_ray(run: RunFunction, todo: Sequence[Mapping[str, Any]], path: Path, processes: int, address: str | None) -> int:
    """Runs every spec of `todo` as one Ray task; each finished run is appended as it arrives. Returns how many ran.

    Without an address a local Ray is started with `processes` CPUs, its workers importing what this
    process imports; with one, tamp_mj must be installed on the cluster's nodes."""
    try:
        import ray
    except ImportError:
        raise UsageError("--backend", "ray is not installed; pip install -e '.[ray]'") from None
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
        task = ray.remote(num_cpus=1)(_guarded)
        pending = [task.remote((run, dict(spec))) for spec in todo]
        bar = tqdm(total=len(pending), desc=f"{path.stem} (ray)", file=sys.stderr)
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            append_record(path, ray.get(finished[0]))
            bar.update()
        bar.close()
    finally:
        if started:
            ray.shutdown()
    return len(todo)
