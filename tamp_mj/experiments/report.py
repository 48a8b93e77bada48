"""The results page: every figure and table made from a scale's JSONL files."""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

from tamp_mj.experiments import claims as C
from tamp_mj.experiments import figures as F
from tamp_mj.experiments.grids import BEST, FAMILIES
from tamp_mj.experiments.records import read_results

RESULTS = ("paper", "best", "best_nondef1", "weights", "ours", "episodes", "random")
"""The results files of the sweeps the report draws, besides the side-by-side families' (grids.FAMILIES)."""

FAMILY_OF = {domain: family for family, domains in FAMILIES.items() for domain in domains}


def _paper_label(spec) -> str:
    limit = spec.get("max_nondef")
    return f"jaxplan-paper (best config, max-nondef-actions {limit})" if limit else "jaxplan-paper (best config)"


RANDOM_LABEL = "random plan (200 steps, open loop)"


def _label_deterministic(record) -> str | None:
    spec = record["spec"]
    if spec["domain"] != "deterministic":
        return None
    if spec["planner"] == "random":
        return RANDOM_LABEL
    return f"jaxplan-guided ({spec['init']} init)" if spec["planner"] == "jaxplan-guided" else _paper_label(spec)


def _label_stochastic(record) -> str | None:
    spec = record["spec"]
    if spec.get("domain") != "stochastic":
        return None
    if spec["planner"] == "random":
        return RANDOM_LABEL
    if "replan" in spec:
        loop = f"closed loop (replan every {spec['replan']})" if spec["replan"] else "open loop (episode)"
        return f"{spec['planner']} {loop}"
    if spec["planner"] == "jaxplan-guided":
        return f"jaxplan-guided open loop ({spec['init']} init)"
    return f"{_paper_label(spec)} open loop"


def _label_episode(record) -> str | None:
    return _label_stochastic(record) if "replan" in record["spec"] else None


def _weight_column(record) -> str:
    limit = record["spec"].get("max_nondef")
    return f"max-nondef-actions {limit}" if limit else "paper (unlimited)"


def _instance_section(records, label, png: Path, title: str, heading: str, alt: str) -> list[str]:
    """A success-per-instance figure and its markdown section (mean steps of the successful plans)."""
    table = F.success_per_instance(records, label)
    steps = F.mean_steps_per_instance(records, label)
    F.plot_instances(table, png, title)
    return [f"## {heading}\n", F.markdown_instance_table(table, steps), f"\n![{alt}]({png.name})\n"]


def _family(record) -> str:
    family = f"{FAMILY_OF[record['spec']['domain']]} domain"
    return f"{RANDOM_LABEL}, {family}" if record["spec"]["planner"] == "random" else family


def _side_by_side(out: Path, scale: str, by_family: dict[str, list], random: list) -> list[str]:
    """Fig. 7, the instance-2 weight sweep and Fig. 8 from both domain families, and the paper's findings beside them.

    `random` holds the random planner's runs: a row of the findings table and of Fig. 8."""
    runs = [r for records in by_family.values() for r in records]
    if not runs:
        return []
    families = [f for f, records in by_family.items() if records]
    sections = ["## Sequential and concurrent domains side by side (vanilla JaxPlan)\n",
                C.markdown_table({f: C.findings(by_family[f], f) for f in families},
                                 {f: C.random_row(random, f) for f in families} if random else None), ""]
    checked = C.physics_check(by_family["concurrent"])
    if checked:
        sections.append(f"Goal-reaching plans of the concurrent domain executed in physics: {checked[0]} of "
                        f"{checked[1]} reached the goal there with every step consistent.\n")
    grid = C.weight_grid(runs)
    shown = ", ".join(str(i) for i in sorted({int(r["spec"]["instance"]) for r in grid}))
    table = F.plan_length_per_weight(grid)
    F.plot_weight(table, out / f"fig7_side_by_side_{scale}.png", "Weight vs plan length, both domain families (paper Fig. 7)")
    sections += [f"### Mean plan length per weight, instances {shown}, seed 0 (paper Fig. 7; 200 = goal not reached)\n",
                 F.markdown_weight_table(table), f"\n![Fig. 7 side by side](fig7_side_by_side_{scale}.png)\n"]
    deterministic = {FAMILIES[f][0] for f in FAMILIES}
    sweep = [r for r in runs if r["spec"]["domain"] in deterministic and int(r["spec"]["instance"]) == 2]
    table = F.plan_length_per_weight(sweep, _family)
    F.plot_weight(table, out / f"weights_instance2_side_by_side_{scale}.png", "Instance 2: weight vs plan length")
    sections += ["### Weight sweep on instance 2, every seed (lr 0.1; 200 = goal not reached)\n",
                 F.markdown_weight_table(table), f"\n![weights side by side](weights_instance2_side_by_side_{scale}.png)\n"]
    best = [r for r in runs if r["spec"]["domain"] in deterministic
            and float(r["spec"]["weight"]) == BEST["weight"] and float(r["spec"]["lr"]) == BEST["lr"]]
    best += [r for r in random if r["spec"]["domain"] in deterministic and FAMILY_OF[r["spec"]["domain"]] in families]
    sections += _instance_section(
        best, _family, out / f"fig8_side_by_side_{scale}.png", "Best configuration: success per instance (paper Fig. 8)",
        "Best configuration (weight 1, lr 0.1), every seed: success per instance (paper Fig. 8)", "Fig. 8 side by side",
    )
    return sections


def write_report(out: Path, scale: str) -> Path:
    """Writes the PNG figures and results_<scale>.md under `out` and returns the markdown's path.

    Every results file is read before any figure is drawn: a line that is no JSON is named on stderr
    and in the page, and left out of the counts; a JSON line that is no run's record is a RecordError."""
    files = {name: out / f"{name}_{scale}.jsonl" for name in (*RESULTS, *FAMILIES)}
    results, unreadable = {}, []
    for name, path in files.items():
        results[name], lines = read_results(path)
        unreadable += [f"{path.name}:{line}" for line in lines]
    for where in unreadable:
        print(f"{out / where}: not a JSON record (cut off or overwritten); left out of the report", file=sys.stderr)
    grid, weights, ours, episodes = results["paper"], results["weights"], results["ours"], results["episodes"]
    best = results["best"] + results["best_nondef1"]
    sections = [f"# JaxPlan results ({scale} grid)\n"]
    if unreadable:
        sections.append(f"**{len(unreadable)} lines that are no JSON record are left out of every count below:** "
                        f"{', '.join(unreadable)}.\n")
    random = results["random"]
    sections += _side_by_side(out, scale, {family: results[family] for family in FAMILIES}, random)
    if grid:
        table = F.plan_length_per_weight(grid)
        F.plot_weight(table, out / f"fig7_weight_{scale}.png")
        sections += ["## Mean plan length per weight, vanilla JaxPlan (paper Fig. 7; 200 = goal not reached)\n",
                     F.markdown_weight_table(table), f"\n![Fig. 7](fig7_weight_{scale}.png)\n"]
        per_instance = F.success_per_instance(grid, lambda r: f"{r['spec']['domain']}, all grid configs")
        sections += ["## Vanilla JaxPlan over the whole grid: runs that reached the goal\n",
                     F.markdown_instance_table(per_instance), ""]
    if weights:
        table = F.plan_length_per_weight(weights, _weight_column)
        F.plot_weight(table, out / f"weights_instance2_{scale}.png", "Vanilla JaxPlan on instance 2: weight vs plan length")
        sections += ["## Weight sweep on instance 2, vanilla JaxPlan (lr 0.1; 200 = goal not reached)\n",
                     F.markdown_weight_table(table), f"\n![weights](weights_instance2_{scale}.png)\n"]
    deterministic = best + ours
    if deterministic:
        deterministic += random
        sections += _instance_section(
            deterministic, _label_deterministic, out / f"fig8_instances_{scale}.png",
            "Deterministic: success per instance (paper Fig. 8)",
            "Deterministic: success per instance (paper Fig. 8), mean steps of the successful plans", "Fig. 8",
        )
    stochastic = best + ours + episodes
    if stochastic:
        stochastic += random
        sections += _instance_section(
            stochastic, _label_stochastic, out / f"stochastic_{scale}.png",
            "Stochastic: success per instance",
            "Stochastic: success per instance (open loop = plan once and execute)", "stochastic",
        )
    if episodes:
        table = F.success_per_instance(episodes, _label_episode)
        medians = F.mean_steps_per_instance(episodes, _label_episode, statistics.median)
        sections += ["## Stochastic episodes: goal reached, median steps of the successful episodes\n",
                     F.markdown_instance_table(table, medians, "median steps"), ""]
    path = out / f"results_{scale}.md"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(sections) + "\n", encoding="utf-8")
    return path
