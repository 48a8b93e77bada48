"""The run specs of each experiment, scaled down for a 2-core CPU by default, or the paper's full size."""

from __future__ import annotations

import itertools
from typing import Any

INSTANCES = (0, 1, 2, 3)
WEIGHTS = (0.005, 0.05, 0.1, 1.0, 10.0)
LEARNING_RATES = (0.01, 0.1, 1.0)
PAPER_EPOCHS = (100, 1000, 10000)
BEST = {"weight": 1.0, "lr": 0.1, "batch": 128}

# The acceptance test of our planner: every instance in at least 4 of these 5 seeds.
OUR_SEEDS = (0, 1, 2, 3, 4)

# name -> (grid epochs, batch, deterministic seeds, stochastic seeds, best-config epochs, best seeds, episodes)
SCALES = {
    "scaled": ((100,), 32, (0,), (0,), 150, (0, 1, 2), 20),
    "full": (PAPER_EPOCHS, 128, (0, 1, 2, 3, 4), (0, 1, 2, 3, 4), 10000, (0, 1, 2, 3, 4), 20),
}

# The best-config runs' domains: on this CPU the scaled runs skip the stochastic domain (the paper never solved it).
BEST_DOMAINS = {"scaled": ("deterministic",), "full": ("deterministic", "stochastic")}

# The weight sweep on instance 2 (the paper's easiest): epochs, batch, seeds.
WEIGHT_SWEEP = {"scaled": (100, 32, (0, 1, 2)), "full": (1000, 128, (0, 1, 2, 3, 4))}

FAMILIES = {"sequential": ("deterministic", "stochastic"), "concurrent": ("concurrent", "concurrent-stochastic")}
"""The domain families run side by side: one primitive per step, and concurrent steps (tamp_mj.pipeline)."""

# The side-by-side runs scaled down for a shared 2-core CPU (batch 32, 100 epochs, lr 0.1, the paper's
# best learning rate; it found the learning rate of little effect): every weight on every instance of
# both domains, seed 0 (Fig. 7), with seeds 0-2 on instance 2 (the weight sweep) and for the best
# configuration on every instance (Fig. 8).
SIDE_BY_SIDE_SEEDS = (0, 1, 2)


def paper_grid(scale: str, family: str = "sequential") -> list[dict[str, Any]]:
    """Vanilla JaxPlan over weight x learning rate x epochs x instance, on both domains of a family."""
    epochs, batch, det_seeds, sto_seeds, *_ = SCALES[scale]
    deterministic, stochastic = FAMILIES[family]
    specs = []
    for domain, seeds in ((deterministic, det_seeds), (stochastic, sto_seeds)):
        for instance, lr, weight, epoch, seed in itertools.product(INSTANCES, LEARNING_RATES, WEIGHTS, epochs, seeds):
            specs.append(_paper(instance, domain, weight, lr, epoch, batch, seed))
    return specs


def best_config(scale: str, extra: dict[str, Any] | None = None, family: str = "sequential") -> list[dict[str, Any]]:
    """Vanilla JaxPlan with the paper's best configuration (plus `extra` options), seed-major so a cut sweep stays balanced."""
    epochs, seeds = SCALES[scale][4], SCALES[scale][5]
    # The family's twin of each of BEST_DOMAINS (which names the sequential ones).
    domains = [twin for twin, base in zip(FAMILIES[family], FAMILIES["sequential"]) if base in BEST_DOMAINS[scale]]
    return [
        {**_paper(instance, domain, BEST["weight"], BEST["lr"], epochs, BEST["batch"], seed), **(extra or {})}
        for domain in domains for seed in seeds for instance in INSTANCES
    ]


def side_by_side(scale: str, family: str) -> list[dict[str, Any]]:
    """One family's share of the side-by-side comparison: Fig. 7, the instance-2 weight sweep and Fig. 8.

    At the full scale these are the paper's grid and the full sweeps on the family's domains."""
    deterministic, stochastic = FAMILIES[family]
    if scale == "full":
        epochs, batch, seeds = WEIGHT_SWEEP[scale]
        sweep = [_paper(2, deterministic, w, BEST["lr"], epochs, batch, s) for s in seeds for w in WEIGHTS]
        return paper_grid(scale, family) + sweep + best_config(scale, family=family)
    (epochs,), batch, *_ = SCALES[scale]
    lr, best = BEST["lr"], BEST["weight"]
    grid = [_paper(i, d, w, lr, epochs, batch, 0) for d in (deterministic, stochastic) for i in INSTANCES for w in WEIGHTS]
    sweep = [_paper(2, deterministic, w, lr, epochs, batch, s) for s in SIDE_BY_SIDE_SEEDS for w in WEIGHTS]
    fig8 = [_paper(i, deterministic, best, lr, epochs, batch, s) for s in SIDE_BY_SIDE_SEEDS for i in INSTANCES]
    # Runs that share a compiled planner (domain, instance, weight) next to each other; duplicates run once.
    return sorted(grid + sweep + fig8, key=lambda spec: (spec["domain"], spec["instance"], spec["weight"]))


def best_config_one_boolean(scale: str) -> list[dict[str, Any]]:
    """The best configuration with the compiler seeing max-nondef-actions = 1 (a variant, not the paper's setup)."""
    return best_config(scale, {"max_nondef": 1})


def weight_sweep(scale: str) -> list[dict[str, Any]]:
    """Vanilla JaxPlan on instance 2 at every weight (lr 0.1), without and with max-nondef-actions = 1."""
    epochs, batch, seeds = WEIGHT_SWEEP[scale]
    return [
        {**_paper(2, "deterministic", weight, BEST["lr"], epochs, batch, seed), **extra}
        for extra in ({}, {"max_nondef": 1}) for seed in seeds for weight in WEIGHTS
    ]


def ours(scale: str) -> list[dict[str, Any]]:
    """Skeleton-guided JaxPlan with its default configuration, and its cold-start variant, on both domains."""
    seeds = OUR_SEEDS
    return [
        {"planner": "jaxplan-guided", "instance": instance, "domain": domain, "seed": seed, "init": init}
        for init in ("reference", "cold") for domain in ("deterministic", "stochastic")
        for instance in INSTANCES for seed in seeds
    ]


def episodes(scale: str) -> list[dict[str, Any]]:
    """Stochastic episodes of ours and the reference planner, closed loop (replan every step) and open loop, seed-major."""
    count = SCALES[scale][6]
    return [
        {"planner": planner, "instance": instance, "domain": "stochastic", "seed": seed, "replan": replan}
        for seed in range(count) for instance in INSTANCES
        for planner in ("jaxplan-guided", "reference") for replan in (1, 0)
    ]


RANDOM_SEEDS = {"scaled": 10, "full": 30}
"""Random plans per (domain, instance): the yardstick row of every table of the report."""


def random_plans(scale: str) -> list[dict[str, Any]]:
    """The random planner (open loop, 200 steps) on every instance of both families' domains, seed-major."""
    domains = [domain for family in FAMILIES.values() for domain in family]
    return [{"planner": "random", "instance": instance, "domain": domain, "seed": seed}
            for seed in range(RANDOM_SEEDS[scale]) for domain in domains for instance in INSTANCES]


def _paper(instance: int, domain: str, weight: float, lr: float, epochs: int, batch: int, seed: int) -> dict[str, Any]:
    return {
        "planner": "jaxplan-paper", "instance": instance, "domain": domain, "weight": weight, "lr": lr,
        "epochs": epochs, "batch": batch, "horizon": 200, "seed": seed,
    }
