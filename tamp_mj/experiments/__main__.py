"""python -m tamp_mj.experiments [run|report] [--full] [--only NAMES] [--processes N] [--backend pool|ray] [--out DIR]."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

from tamp_mj.experiments import grids
from tamp_mj.experiments.closed_loop import run_episode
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
}
DEFAULT_OUT = Path(__file__).resolve().parent.parent.parent / "docs" / "results"


def main(argv: list[str] | None = None) -> None:
    """Runs the sweeps (resuming from their JSONL files) and writes figures and tables."""
    parser = argparse.ArgumentParser(prog="python -m tamp_mj.experiments", description=__doc__)
    parser.add_argument("command", nargs="?", default="all", choices=("all", "run", "report"))
    parser.add_argument("--full", action="store_true", help="the paper's full grid (hours; for a GPU or a big machine)")
    parser.add_argument("--only", default=",".join(EXPERIMENTS), help=f"comma-separated subset of {','.join(EXPERIMENTS)}")
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--backend", default="pool", choices=("pool", "ray"), help="worker processes here, or Ray")
    parser.add_argument("--address", default=None, help="a Ray cluster's address (default: start Ray locally)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    scale = "full" if args.full else "scaled"
    if args.command in ("all", "run"):
        for name in args.only.split(","):
            make_specs, run = EXPERIMENTS[name]
            path = args.out / f"{name}_{scale}.jsonl"
            ran = run_sweep(run, make_specs(scale), path, args.processes, backend=args.backend, address=args.address)
            print(f"{name}: {ran} new runs")
    if args.command in ("all", "report"):
        print(f"wrote {write_report(args.out, scale)}")


if __name__ == "__main__":
    main()
