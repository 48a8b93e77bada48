"""The TAMP planner's options: each one's default beside its type, range and what it does."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields
from typing import Any, Mapping

from tamp_mj.planners.options import REPLAN, Option, OptionSchema, boolean, choice, integer, real


def _option(default: Any, option: Option) -> Any:
    return dataclasses.field(default=default, metadata={"option": option})


@dataclass(frozen=True)
class TampOptions:
    """Everything the planner can be told; `from_mapping` checks names, types and ranges."""

    samples: int = _option(64, integer("moves sampled per (state, boolean) request", 1, 1024))
    sampling: str = _option("targets", choice(
        "'targets': aim moved fluents uniformly over the instance's range; 'box': +-sample_range", "targets", "box"))
    iterations: int = _option(30, integer("gradient iterations of the move proposer (0: sampling only)", 0, 1000))
    sample_range: float = _option(1 / 3, real("half-width of the sampling box, as a fraction of the task's scale", 1e-3, 10.0))
    learning_rate: float = _option(0.02, real("Adam step of the proposer, as a fraction of the task's scale", 1e-5, 1.0))
    weight: float = _option(1.0, real("sigmoid weight of the relaxed model at the first gradient iteration", 1e-3, 1e3))
    final_weight: float = _option(10.0, real("sigmoid weight at the last iteration (annealed geometrically)", 1e-3, 1e3))
    snap: bool = _option(True, boolean("snap a final move onto landmark values when no iterate works"))
    expand_snaps: bool = _option(False, boolean(
        "snap a state's failed samples at its first expansion (off: at its first resample, if the search comes back)"))
    snap_radius: float = _option(0.05, real("how far a snap may move a fluent, as a fraction of the scale", 0.0, 1.0))
    screen: bool = _option(True, boolean("skip requests whose relaxed objective is exactly 0 at every sample"))
    domain_heuristic: bool = _option(True, boolean("use the can_storage heuristic when the model has its fluents"))
    max_expansions: int = _option(3000, integer("search budget in expanded states", 1, 10**7))
    time_limit: float = _option(300.0, real("search budget in seconds", 0.1, 1e6))
    expand_batch: int = _option(1, integer("states expanded together (their proposals share one batch)", 1, 64))
    plateau: int = _option(3, integer("expansions without a better h after which plateau_batch states are expanded together", 0, 10**7))
    plateau_batch: int = _option(2, integer("states expanded together on a plateau (1: no wider than off it)", 1, 64))
    retries: int = _option(3, integer("times a state whose move requests found nothing is tried again, with fresh samples", 0, 100))
    variants: bool = _option(True, boolean(
        "once the search comes back to a state, also try moves before the booleans that work without one"))
    restarts: bool = _option(True, boolean(
        "where the search stalls, restart it from the start: ties broken at random, from the third attempt on committed to a goal alternative"))
    stall: int = _option(30, integer("expansions without a better h after which an attempt counts as stalled", 1, 10**7))
    spread_first: bool = _option(True, boolean(
        "the first attempt already spreads placements (ranked after fewer steps); off: the first is plain"))
    spread: int = _option(3, integer("working moves a spreading attempt tries before each boolean that works alone", 0, 64))
    improve: float = _option(0.0, real(
        "anytime: once a plan is found, go on with bounded attempts for this many times the time to it (0: stop)", 0.0, 1e3))
    move_successors: bool = _option(False, boolean("also try moves alone as successors (always on without booleans)"))
    move_candidates: int = _option(3, integer("successors kept from one move-alone request", 1, 64))
    shorten: bool = _option(True, boolean("cut detours from the found plan, checked in the exact model"))
    merge: bool = _option(True, boolean("merge consecutive steps into one where the exact model allows it"))
    jaxplan: str = _option("auto", choice(
        "optimise the plan's moves with JaxPlan after the search: 'auto' in stochastic models only (in a deterministic "
        "one a fixed skeleton's exact return is set by its goal step, which no move changes), 'true' always, 'false' never",
        "auto", "true", "false"))
    jaxplan_iterations: int = _option(30, integer("JaxPlan iterations over the whole plan", 1, 100000))
    jaxplan_batch: int = _option(8, integer("JaxPlan rollouts per iteration", 1, 4096))
    jaxplan_lr: float = _option(0.02, real("JaxPlan's Adam learning rate (moves in RDDL units)", 1e-6, 10.0))
    jaxplan_weight: float = _option(1.0, real("JaxPlan's sigmoid weight", 1e-3, 1e3))
    jaxplan_init: str = _option("search", choice(
        "'search' starts JaxPlan at the search's moves, 'cold' near zero", "search", "cold"))
    reuse: bool = _option(True, boolean("keep following the previous plan while it still reaches the goal (closed loop)"))
    progress: bool = _option(True, boolean("print progress lines to stderr"))
    replan: int | None = _option(None, REPLAN)

    @classmethod
    def from_mapping(cls, options: Mapping[str, Any]) -> "TampOptions":
        """Options from key=value pairs; UsageError names an unknown key or a bad value."""
        return cls(**OPTIONS.parse(options))


OPTIONS = OptionSchema("jaxplan", {field.name: field.metadata["option"] for field in fields(TampOptions)})
"""The schema the registry's planner carries, so that a command checks its options before writing anything."""
