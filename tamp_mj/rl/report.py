"""The baseline's report: every run's learning curve in one figure, and the evaluation table in markdown."""

from __future__ import annotations

import json
from pathlib import Path

from tamp_mj.errors import UsageError
from tamp_mj.rl.curves import Curve, plot_runs
from tamp_mj.rl.evaluate import load_evaluations, table


def report(root: Path, png: Path) -> str:
    """Draws the curves of every run under `root` into `png` (and, for runs that timed their episodes, against wall
    time into `<png>_wall.png`) and returns the markdown tables of training and evaluation."""
    runs = sorted(p.parent for p in root.glob("*/train.json"))
    if not runs:
        raise UsageError("out", f"no runs under {root} (no {root}/*/train.json): train one first")
    curves = {run.name: Curve(**json.loads((run / "curve.json").read_text())) for run in runs}
    plot_runs(curves, "RL baseline on the symbolic environment (training episodes)", png)
    timed = {name: curve for name, curve in curves.items() if curve.wall_seconds}
    if timed:
        plot_runs(timed, "RL baseline on the symbolic environment (training episodes, wall time)",
                  png.with_name(f"{png.stem}_wall{png.suffix}"), wall=True)
    lines = ["| run | steps | wall s | steps/s | training episodes | reached the goal | first goal at step |", "|---|---|---|---|---|---|---|"]
    for run in runs:
        s = json.loads((run / "train.json").read_text())
        first = s["first_success_at_step"]
        lines.append(
            f"| {run.name} | {s.get('trained_steps', s['config']['steps'])} | {s['wall_seconds']:.0f} | {s['steps_per_second']:.0f} | {s['episodes']} | "
            f"{s['training_successes']} | {'never' if first is None else first} |"
        )
    evaluations, stale = load_evaluations(root)
    notes = [f"(not shown: {path} describes no model.zip beside it, an earlier one perhaps: evaluate the run again)" for path in stale]
    return "\n".join([*lines, "", table(evaluations), *notes, "", f"(curves: {png})"])
