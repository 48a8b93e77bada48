"""The paper's four findings about vanilla JaxPlan, checked against one domain family's runs."""

from __future__ import annotations

from typing import Iterable

from tamp_mj.experiments.figures import NO_PLAN, Record
from tamp_mj.experiments.grids import BEST, FAMILIES, INSTANCES, WEIGHTS

PAPER = {
    "weight": "weight 1.0 gives the shortest plans",
    "instance 2": "instance 2 is solved most often",
    "instance 3": "instance 3 is never solved",
    "stochastic": "the stochastic domain is never solved",
}


def _runs(records: Iterable[Record]) -> list[Record]:
    return [r for r in records if "error" not in r["result"] and r["spec"]["planner"] == "jaxplan-paper"]


def _solved(records: list[Record]) -> str:
    return f"{sum(bool(r['result']['success']) for r in records)}/{len(records)}"


def _length(record: Record) -> float:
    return float(record["result"]["steps"]) if record["result"]["success"] else float(NO_PLAN)


def weight_grid(records: Iterable[Record]) -> list[Record]:
    """The seed-0 runs of the (domain, instance) pairs that were run at every weight: Fig. 7's runs."""
    runs = [r for r in _runs(records) if r["spec"]["seed"] == 0]
    weights: dict[tuple, set[float]] = {}
    for r in runs:
        weights.setdefault((r["spec"]["domain"], r["spec"]["instance"]), set()).add(float(r["spec"]["weight"]))
    complete = {pair for pair, seen in weights.items() if seen >= set(WEIGHTS)}
    return [r for r in runs if (r["spec"]["domain"], r["spec"]["instance"]) in complete]


def findings(records: Iterable[Record], family: str) -> dict[str, str]:
    """What the family's runs say about each finding in PAPER, in a few words with the counts."""
    runs = _runs(records)
    deterministic, stochastic = FAMILIES[family]
    grid = weight_grid(runs)
    means = {}
    for weight in WEIGHTS:
        lengths = [_length(r) for r in grid if float(r["spec"]["weight"]) == weight]
        if lengths:
            means[weight] = sum(lengths) / len(lengths)
    result = {}
    if means:
        best = min(means.values())
        winners = [w for w, m in means.items() if m == best]
        shown = ", ".join(f"{w:g}: {m:.1f}" for w, m in means.items())
        verdict = "yes" if winners == [1.0] else ("tied" if 1.0 in winners else "no")
        result["weight"] = f"{verdict} (mean plan length per weight, 200 = no goal: {shown})"
    best_runs = [r for r in runs if r["spec"]["domain"] == deterministic
                 and float(r["spec"]["weight"]) == BEST["weight"] and float(r["spec"]["lr"]) == BEST["lr"]]
    per_instance = {i: [r for r in best_runs if int(r["spec"]["instance"]) == i] for i in INSTANCES}
    per_instance = {i: rs for i, rs in per_instance.items() if rs}
    if per_instance:
        rate = {i: sum(bool(r["result"]["success"]) for r in rs) / len(rs) for i, rs in per_instance.items()}
        top = max(rate.values())
        verdict = "no" if rate.get(2, 0.0) < top else ("yes" if [i for i, v in rate.items() if v == top] == [2] else "tied")
        shown = ", ".join(f"{i}: {_solved(rs)}" for i, rs in per_instance.items())
        result["instance 2"] = f"{verdict} (best configuration, solved per instance: {shown})"
    third = [r for r in runs if int(r["spec"]["instance"]) == 3]
    if third:
        solved = sum(bool(r["result"]["success"]) for r in third)
        result["instance 3"] = f"{'yes' if solved == 0 else 'no'} ({_solved(third)} runs on instance 3)"
    noisy = [r for r in runs if r["spec"]["domain"] == stochastic]
    if noisy:
        solved = sum(bool(r["result"]["success"]) for r in noisy)
        result["stochastic"] = f"{'yes' if solved == 0 else 'no'} ({_solved(noisy)} stochastic runs, open loop)"
    return result


def random_row(records: Iterable[Record], family: str) -> str:
    """What random plans did in the family's two domains: solved per instance of the deterministic one, and in all of the stochastic one."""
    runs = [r for r in records if "error" not in r["result"] and r["spec"]["planner"] == "random"]
    deterministic, stochastic = FAMILIES[family]
    per_instance = {i: [r for r in runs if r["spec"]["domain"] == deterministic and int(r["spec"]["instance"]) == i]
                    for i in INSTANCES}
    shown = ", ".join(f"{i}: {_solved(rs)}" for i, rs in per_instance.items() if rs)
    noisy = [r for r in runs if r["spec"]["domain"] == stochastic]
    parts = [f"solved per instance: {shown}"] if shown else []
    if noisy:
        parts.append(f"stochastic: {_solved(noisy)}")
    return "; ".join(parts) or "-"


def physics_check(records: Iterable[Record]) -> tuple[int, int] | None:
    """Of the goal-reaching plans executed in physics: how many reached the goal there with every step consistent."""
    checked = [r["result"]["physics"] for r in _runs(records) if "physics" in r["result"]]
    if not checked:
        return None
    good = sum(p["goal_reached"] and p["consistent_steps"] == p["steps"] for p in checked)
    return good, len(checked)


RANDOM_CLAIM = "*a random plan* (the yardstick: 200 steps, open loop; concurrent steps in the concurrent domains)"


def markdown_table(by_family: dict[str, dict[str, str]], random: dict[str, str] | None = None) -> str:
    """The paper's findings beside what each family gives, and what random plans give (`random`: family -> random_row)."""
    lines = ["| the paper found | " + " | ".join(f"{f} domain here" for f in by_family) + " |",
             "|---|" + "---|" * len(by_family)]
    for key, claim in PAPER.items():
        lines.append(f"| {claim} | " + " | ".join(found.get(key, "-") for found in by_family.values()) + " |")
    if random:
        lines.append(f"| {RANDOM_CLAIM} | " + " | ".join(random.get(f, "-") for f in by_family) + " |")
    return "\n".join(lines)
