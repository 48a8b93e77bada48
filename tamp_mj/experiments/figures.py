"""The paper's figures from a results file: plan length per weight (Fig. 7), success per instance (Fig. 8), as PNG and markdown."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tamp_mj.experiments.grids import INSTANCES, WEIGHTS  # noqa: E402

NO_PLAN = 200
"""The plan length the paper plots when no plan reached the goal."""

Record = dict[str, Any]


def _ok(records: Iterable[Record]) -> list[Record]:
    return [r for r in records if "error" not in r["result"]]


def _length(record: Record) -> float:
    result = record["result"]
    return float(result["steps"]) if result["success"] else float(NO_PLAN)


def _group(records: Iterable[Record], key: Callable[[Record], Any], value: Callable[[Record], float]) -> dict[Any, list[float]]:
    groups: dict[Any, list[float]] = defaultdict(list)
    for record in records:
        groups[key(record)].append(value(record))
    return groups


def _mean(values: Sequence[float]) -> float:
    return sum(values) / len(values) if values else float("nan")


def _domain(record: Record) -> str:
    return str(record["spec"]["domain"])


def plan_length_per_weight(
    records: Iterable[Record], column: Callable[[Record], str] = _domain
) -> dict[str, dict[float, tuple[float, int]]]:
    """Per column (the domain by default), per weight: the mean plan length (200 = no goal) and the number of runs."""
    rows = [r for r in _ok(records) if r["spec"]["planner"] == "jaxplan-paper"]
    table: dict[str, dict[float, tuple[float, int]]] = {}
    # Columns in the order the records first show them: a grid lists its baseline first.
    for name in dict.fromkeys(column(r) for r in rows):
        groups = _group([r for r in rows if column(r) == name], lambda r: float(r["spec"]["weight"]), _length)
        table[name] = {w: (_mean(groups[w]), len(groups[w])) for w in WEIGHTS if groups.get(w)}
    return table


def success_per_instance(records: Iterable[Record], label: Callable[[Record], str | None]) -> dict[str, dict[int, tuple[float, int]]]:
    """Per label (a planner variant, or None to skip a record), per instance: success frequency and run count."""
    table: dict[str, dict[int, tuple[float, int]]] = defaultdict(dict)
    groups: dict[tuple[str, int], list[float]] = defaultdict(list)
    for record in _ok(records):
        name = label(record)
        if name is not None:
            groups[(name, int(record["spec"]["instance"]))].append(float(record["result"]["success"]))
    for (name, instance), values in sorted(groups.items()):
        table[name][instance] = (_mean(values), len(values))
    return dict(table)


def mean_steps_per_instance(
    records: Iterable[Record], label: Callable[[Record], str | None], average: Callable[[Sequence[float]], float] = _mean
) -> dict[str, dict[int, float]]:
    """Per label, per instance: the mean (or `average`) plan length over the successful runs."""
    groups: dict[tuple[str, int], list[float]] = defaultdict(list)
    for record in _ok(records):
        name = label(record)
        if name is not None and record["result"]["success"]:
            groups[(name, int(record["spec"]["instance"]))].append(float(record["result"]["steps"]))
    table: dict[str, dict[int, float]] = defaultdict(dict)
    for (name, instance), values in groups.items():
        table[name][instance] = average(values)
    return dict(table)


def markdown_weight_table(table: dict[str, dict[float, tuple[float, int]]]) -> str:
    """Fig. 7's numbers as a markdown table."""
    lines = ["| weight | " + " | ".join(f"{d} mean length (runs)" for d in table) + " |",
             "|---|" + "---|" * len(table)]
    for weight in WEIGHTS:
        cells = [f"{table[d][weight][0]:.1f} ({table[d][weight][1]})" if weight in table[d] else "-" for d in table]
        lines.append(f"| {weight:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def markdown_instance_table(
    table: dict[str, dict[int, tuple[float, int]]], steps: dict[str, dict[int, float]] | None = None, word: str = "steps"
) -> str:
    """Success frequency per instance (Fig. 8's numbers) per label, with a plan length (`word` names it) if given."""
    lines = ["| planner | " + " | ".join(f"instance {i}" for i in INSTANCES) + " |", "|---|" + "---|" * len(INSTANCES)]
    for name, row in table.items():
        cells = []
        for instance in INSTANCES:
            if instance not in row:
                cells.append("-")
                continue
            rate, count = row[instance]
            length = (steps or {}).get(name, {}).get(instance)
            cells.append(f"{rate * count:.0f}/{count}" + (f", {length:.1f} {word}" if length is not None else ""))
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot_weight(table: dict[str, dict[float, tuple[float, int]]], path: Path, title: str = "Vanilla JaxPlan: weight vs plan length (paper Fig. 7)") -> None:
    """Fig. 7: mean plan length per weight, one bar group per column of the table."""
    fig, ax = plt.subplots(figsize=(7, 4.8))
    width = 0.8 / max(1, len(table))
    for k, (domain, row) in enumerate(table.items()):
        xs = [i + k * width for i, w in enumerate(WEIGHTS) if w in row]
        ax.bar(xs, [row[w][0] for w in WEIGHTS if w in row], width, label=domain)
    ax.set_xticks([i + 0.4 - width / 2 for i in range(len(WEIGHTS))], [f"{w:g}" for w in WEIGHTS])
    ax.set_xlabel("weight (sigmoid_weight)")
    ax.set_ylabel(f"mean plan length ({NO_PLAN} = goal not reached)")
    ax.set_ylim(0, NO_PLAN * 1.05)
    _save(fig, ax, title, path, legend_below=0.15)


def plot_instances(table: dict[str, dict[int, tuple[float, int]]], path: Path, title: str) -> None:
    """Fig. 8: success frequency per instance, one bar per label."""
    fig, ax = plt.subplots(figsize=(7, 4.8))
    width = 0.8 / max(1, len(table))
    for k, (name, row) in enumerate(table.items()):
        ax.bar([i + k * width for i in INSTANCES], [row.get(i, (0.0, 0))[0] for i in INSTANCES], width, label=name)
    ax.set_xticks([i + 0.4 - width / 2 for i in INSTANCES], [f"instance {i}" for i in INSTANCES])
    ax.set_ylabel("success frequency")
    ax.set_ylim(0, 1.05)
    _save(fig, ax, title, path, legend_below=0.1)


def _save(fig, ax, title: str, path: Path, legend_below: float) -> None:
    """Titles the figure, puts the legend `legend_below` (axes fraction) under the axes, and writes the PNG."""
    ax.set_title(title)
    # Below the axes: inside them the legend hides bars.
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -legend_below), ncol=2)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
