"""Learning curves: every finished training episode, and the figure of the success rate over the last episodes and the
episode length, against training steps."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

WINDOW = 100
"""Episodes over which the learning curve's success rate and length are averaged."""


@dataclass
class Curve:
    """Every finished training episode: the step count at its end, its length and whether it reached the goal."""

    timesteps: list[int] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)
    successes: list[bool] = field(default_factory=list)
    wall_seconds: list[float] = field(default_factory=list)
    """Seconds of training at each episode's end (absent from runs recorded before it was)."""

    def success_rate(self, last: int = WINDOW) -> float:
        """The fraction of the last `last` episodes that reached the goal (0 with none)."""
        recent = self.successes[-last:]
        return float(np.mean(recent)) if recent else 0.0


def rolling(values: Sequence[float], window: int) -> np.ndarray:
    """The mean of each value and the up to `window - 1` values before it."""
    data = np.asarray(values, dtype=float)
    sums = np.cumsum(np.concatenate([[0.0], data]))
    counts = np.minimum(np.arange(1, len(data) + 1), window)
    return (sums[1:] - sums[np.maximum(0, np.arange(1, len(data) + 1) - window)]) / counts


def plot_runs(curves: dict[str, Curve], title: str, path: Path, window: int = WINDOW, wall: bool = False) -> Path:
    """One line per run: success rate (rolling over `window` episodes) and episode length (same window),
    against training steps, or against wall seconds (`wall`, for runs that recorded them)."""
    from matplotlib.figure import Figure  # half a second to import: only when drawing

    figure = Figure(figsize=(10, 4), dpi=100)
    success, length = figure.subplots(1, 2)
    for label, curve in curves.items():
        if not curve.timesteps or (wall and not curve.wall_seconds):
            continue
        steps = np.asarray(curve.wall_seconds if wall else curve.timesteps)
        success.plot(steps, rolling(curve.successes, window), label=label)
        length.plot(steps, rolling(curve.lengths, window), label=label)
    success.set_ylim(-0.02, 1.02)
    length.set_ylim(bottom=0)
    success.set_ylabel(f"success rate (last {window} episodes)")
    length.set_ylabel(f"episode length (last {window} episodes)")
    for ax in (success, length):
        ax.set_xlabel("wall seconds of training" if wall else "training steps")
        ax.grid(alpha=0.3)
    success.legend(fontsize=7, loc="best")
    figure.suptitle(title, fontsize=9)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path)
    return path


def plot_run(curve: Curve, title: str, path: Path) -> Path:
    """The learning curve of one run."""
    return plot_runs({"this run": curve}, title, path)
