"""python -m tamp_mj.experiments [run|report] [--full] [--only NAMES] [--processes N] [--backend pool|ray] [--out DIR]."""

from __future__ import annotations

import argparse
import os
import sys
from functools import partial
from pathlib import Path

from tamp_mj import interrupts
from tamp_mj.errors import RecordError, RunsLost, TampError, UsageError
from tamp_mj.experiments import grids
from tamp_mj.experiments.closed_loop import run_episode
from tamp_mj.experiments.ray_backend import require_ray
from tamp_mj.experiments.records import read_records
from tamp_mj.experiments.report import write_report
from tamp_mj.experiments.sweep import run_sweep
from tamp_mj.experiments.tasks import plan_and_execute, plan_once

EXPERIMENTS = {
    "paper": (grids.paper_grid, plan_once),
    "best": (grids.best_config, plan_once),
    "best_nondef1": (grids.best_config_one_boolean, plan_once),
    "weights": (grids.weight_sweep, plan_once),
    "ours": (grids.ours, plan_once),
    "episodes": (grids.episodes, run_episode),
    "sequential": (partial(grids.side_by_side, family="sequential"), plan_once),
    "concurrent": (partial(grids.side_by_side, family="concurrent"), plan_and_execute),
    "random": (grids.random_plans, plan_once),
}
DEFAULT_OUT = Path(__file__).resolve().parent.parent.parent / "docs" / "results"


def _experiment_names(text: str) -> list[str]:
    """The comma-separated experiment names of --only; argparse reports an unknown one."""
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in EXPERIMENTS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(f"unknown experiment {', '.join(map(repr, unknown)) or 'list'}; choose from {', '.join(EXPERIMENTS)}")
    return names


def _processes(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _results_folder(out: Path, command: str, scale: str) -> None:
    """Checks --out before anything runs: a folder that exists or can be made and is writable; for
    `report`, one that holds results of the scale. UsageError('--out', reason) otherwise."""
    if out.exists() and not out.is_dir():
        raise UsageError("--out", f"{out} exists and is not a directory")
    if command == "report":
        if not any(read_records(path) for path in out.glob(f"*_{scale}.jsonl")):
            raise UsageError("--out", f"no results (*_{scale}.jsonl) under {out}; run the sweeps first")
        return
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise UsageError("--out", f"cannot create {out}: {error.strerror or error}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise UsageError("--out", f"cannot write in {out}")


def main(argv: list[str] | None = None) -> int:
    """Runs the sweeps (resuming from their JSONL files) and writes figures and tables.

    Returns 0; 1 if runs were lost or a file could not be written; 2 on bad input (a one-line error
    naming the option); 130 if interrupted."""
    parser = argparse.ArgumentParser(prog="python -m tamp_mj.experiments", description=__doc__)
    parser.add_argument("command", nargs="?", default="all", choices=("all", "run", "report"))
    parser.add_argument("--full", action="store_true", help="the paper's full grid (hours; for a GPU or a big machine)")
    parser.add_argument("--only", type=_experiment_names, default=list(EXPERIMENTS), help=f"comma-separated subset of {','.join(EXPERIMENTS)}")
    parser.add_argument("--processes", type=_processes, default=2)
    parser.add_argument("--backend", default="pool", choices=("pool", "ray"), help="worker processes here, or Ray")
    parser.add_argument("--address", default=None, help="a Ray cluster's address (default: start Ray locally)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    if args.address is not None and args.backend != "ray":
        parser.error("--address: needs --backend ray (the process pool runs here)")
    scale = "full" if args.full else "scaled"
    paths = [args.out / f"{name}_{scale}.jsonl" for name in args.only]
    status = 0
    try:
        if args.backend == "ray" and args.command in ("all", "run"):
            require_ray()  # before --out is made
        _results_folder(args.out, args.command, scale)
        if args.command in ("all", "run"):
            for name, path in zip(args.only, paths):
                make_specs, run = EXPERIMENTS[name]
                try:
                    ran = run_sweep(run, make_specs(scale), path, args.processes, backend=args.backend, address=args.address)
                except RunsLost as error:
                    print(f"error: {error}", file=sys.stderr)
                    ran, status = error.recorded, 1
                print(f"{name}: {ran} new runs")
        if args.command in ("all", "report"):
            print(f"wrote {write_report(args.out, scale)}")
    except (UsageError, RecordError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except (TampError, OSError) as error:
        shown = f"{error.filename}: {error.strerror or error}" if isinstance(error, OSError) and error.filename else error
        print(f"error: {shown}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        kept = sum(len(read_records(path)) for path in paths)
        print(f"interrupted, {kept} runs kept", file=sys.stderr)
        return 130
    return status


if __name__ == "__main__":
    with interrupts.catch_interrupts():  # a Ctrl-C that lands in JAX's gc callback is not lost
        status = main()
    if status == 130:
        # Issue 18 saw an interrupted inline sweep crash (SIGSEGV, exit 139) after its last line was printed,
        # so in the interpreter's teardown, where JAX's atexit clean-up destroys the XLA client. Every
        # record is on disk by now and the workers have ended: skip the teardown.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    sys.exit(status)
