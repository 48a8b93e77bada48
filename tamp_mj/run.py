"""`python -m tamp_mj.run instance=1 --plan reference`: plan, execute in physics with the mirror checking every step, report."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from tamp_mj import interrupts
from tamp_mj.abstraction import read_fluents
from tamp_mj.episode import FAILURES, ExecutorWorld, run_episode
from tamp_mj.errors import RendererError, TampError, UsageError
from tamp_mj.executor import Executor, Mismatch, StepRecord, consistency_rate
from tamp_mj.output_dir import ARTIFACTS, OutputDir, write_json
from tamp_mj.planners import get_planner
from tamp_mj.planners.options import FALSE_WORDS, TRUE_WORDS, Option, boolean, choice, integer, schema_of, text
from tamp_mj.problem import Problem, load_problem
from tamp_mj.rddl_files import DOMAINS, domain_path, instance_path
from tamp_mj.realisable import plan_for_arm
from tamp_mj.arms import ARMS, RUN_ARM
from tamp_mj.scene import build_scene

USAGE = (
    "usage: python -m tamp_mj.run [instance=0..3|PATH] [--plan reference|jaxplan|jaxplan-guided|jaxplan-paper] "
    f"[domain={'|'.join(DOMAINS)}|PATH] [seed=N] [render=true|false] [out=DIR] [replan=K] "
    "[on_mismatch=continue|stop] [arm=jaco|gantry] [KEY=VALUE planner options]"
)

MAX_SEED = 2**32 - 1
"""JAX's random keys take 32-bit seeds."""

RUN_OPTIONS: dict[str, Option] = {
    "instance": text("0..3 (the paper's instances) or the path of an instance file (default 0)"),
    "domain": text(f"{', '.join(DOMAINS)} or the path of a domain file (default deterministic)"),
    "plan": text("the planner, also as --plan NAME (default reference)"),
    "seed": integer("the noise of the stochastic domain and the planner's (default 0)", minimum=0, maximum=MAX_SEED),
    "render": boolean("write run.mp4 and frames/ (default true)"),
    "out": text("the output directory (default out); a finished run replaces the previous run's files there"),
    "replan": integer("replan every K steps from the state physics reads back (default: plan once)", minimum=1),
    "on_mismatch": choice("what a disagreement of the mirror does (default continue)", "continue", "stop"),
    "arm": choice(f"the arm that executes the plan (default {RUN_ARM})", *ARMS),
}
"""The run's own options, typed and checked as planners' options are (tamp_mj.planners.options)."""


@dataclass(frozen=True)
class Options:
    """What one run does, as read from the command line."""

    instance: str = "0"
    domain: str = "deterministic"
    plan: str = "reference"
    seed: int = 0
    render: bool = True
    out: Path = Path("out")
    replan: int | None = None
    stop_at_mismatch: bool = False
    arm: str = RUN_ARM
    planner_options: dict[str, Any] = field(default_factory=dict)


def parse_args(argv: Sequence[str]) -> Options:
    """Reads key=value options and `--plan NAME`, and checks every one, the planner's included, before
    anything runs; UsageError (or InstanceError for a file) names the first offending option."""
    values = _key_values(argv)
    planner_options = {k: v for k, v in values.items() if k not in RUN_OPTIONS}
    replan = _run_option(values, "replan", None)
    if replan is not None:
        planner_options["replan"] = replan
    mismatch = _run_option(values, "on_mismatch", "continue")
    instance, domain = values.get("instance", "0"), values.get("domain", "deterministic")
    instance_path(instance)
    domain_path(domain)
    out = values.get("out", "out")
    if not out:
        raise UsageError("out", "must name a directory")
    plan = values.get("plan", "reference")
    return Options(
        instance=instance,
        domain=domain,
        plan=plan,
        seed=_run_option(values, "seed", 0),
        render=_run_option(values, "render", True),
        out=Path(out),
        replan=replan,
        stop_at_mismatch=mismatch == "stop",
        arm=_run_option(values, "arm", RUN_ARM),
        planner_options=_planner_options(plan, planner_options),
    )


def _key_values(argv: Sequence[str]) -> dict[str, str]:
    """The command line's key=value pairs (with --plan NAME as plan=NAME); UsageError for anything else or a key given twice."""
    values: dict[str, str] = {}
    args = list(argv)
    while args:
        arg = args.pop(0)
        if arg in ("-h", "--help"):
            raise UsageError("help", USAGE)
        if arg == "--plan" or arg.startswith("--plan="):
            if "=" in arg:
                key, value = "plan", arg.split("=", 1)[1]
            elif args:
                key, value = "plan", args.pop(0)
            else:
                raise UsageError("--plan", "needs a planner name")
        elif "=" in arg and not arg.startswith("-") and arg.split("=", 1)[0].strip():
            key, value = (part.strip() for part in arg.split("=", 1))
        else:
            raise UsageError(arg, f"expected key=value or --plan NAME; {USAGE}")
        if key in values:
            raise UsageError("--plan" if arg.startswith("--plan") else key, f"given twice ({values[key]!r} and {value!r})")
        values[key] = value
    return values


def _planner_options(plan: str, given: dict[str, str]) -> dict[str, Any]:
    """The planner's options, checked and typed by its schema; a planner without one gets them typed loosely."""
    # A KeyboardInterrupt inside jaxlib's module initialisation crashes the interpreter; it waits until the import is done.
    with interrupts.deferred():
        planner = get_planner(plan)
    interrupts.check()
    schema = schema_of(planner)
    if schema is None:
        return {key: _typed(value) for key, value in given.items()}
    return schema.parse(given, elsewhere=RUN_OPTIONS)


def _run_option(values: dict[str, str], name: str, default: Any) -> Any:
    """The run option `name` as its Option types it, or `default` when not given."""
    return RUN_OPTIONS[name].parse(name, values[name]) if name in values else default


def _typed(value: str) -> Any:
    """A planner option's value: a number or a boolean (in the words every option takes) when it reads as one, else the text."""
    for convert in (int, float):
        try:
            return convert(value)
        except ValueError:
            pass
    word = value.strip().lower()
    if word in TRUE_WORDS:
        return True
    if word in FALSE_WORDS:
        return False
    return value


def help_text(argv: Sequence[str]) -> str:
    """Usage, the run's own options and, for the planner that `--plan` names, its options."""
    lines = [USAGE, "", "options:"]
    width = max(len(name) for name in RUN_OPTIONS)
    lines += [f"  {name:<{width}}  {option.describe():<22} {option.help}" for name, option in RUN_OPTIONS.items()]
    plan = None
    for arg, following in zip(argv, [*argv[1:], None]):
        if arg.startswith("--plan="):
            plan = arg.split("=", 1)[1]
        elif arg == "--plan" and following is not None:
            plan = following
    try:
        schema = schema_of(get_planner(plan)) if plan else None
    except TampError as error:
        lines += ["", f"({error})"]
        schema = None
    if schema is not None:
        lines += ["", f"options of the {plan} planner:", schema.describe()]
    elif not plan:
        lines += ["", "each planner's options: python -m tamp_mj.run --plan NAME --help"]
    lines += ["", "exit status: 0 goal reached and the mirror agreed at every step, 1 otherwise, 2 bad input, 130 interrupted"]
    return "\n".join(lines)


@dataclass
class RunResult:
    """Everything a run measured, as report.json holds it."""

    options: Options
    problem: Problem
    records: list[StepRecord]
    goal_reached: bool
    goal_reached_in_physics: bool
    planning_seconds: float
    physics_seconds: float
    rendering_seconds: float
    sim_seconds: float
    plans: list[dict[str, Any]]
    stopped_because: str
    video: Path | None
    stop: str = "plan_ended"
    """Why the run stopped, as a code: one of tamp_mj.episode.Stop's values."""

    @property
    def success(self) -> bool:
        """The goal reached, in prediction and in physics, with the mirror agreeing at every step."""
        return self.goal_reached and self.goal_reached_in_physics and all(r.consistent for r in self.records)


def execute(options: Options, log=print) -> RunResult:
    """Plans, executes in physics (replanning every `replan` steps if asked) and renders; prints a row per step.

    A planner failure or a physics blow-up in mid-run ends the episode with its reason; the steps
    executed so far are kept for the summary and report.json."""
    problem = load_problem(options.instance, options.domain)
    planner = get_planner(options.plan)
    scene = build_scene(problem, options.arm)
    recorder = None
    if options.render:
        from tamp_mj.render import VideoRecorder  # rendering needs OpenGL; load it only when used

        recorder = VideoRecorder(scene, options.out / "run.mp4", options.out / "frames")
    try:
        world = ExecutorWorld(Executor(problem, seed=options.seed, scene=scene, observer=recorder), seed=options.seed)
        log(f"planning with {options.plan} for {problem.name} ...", file=sys.stderr)
        log(_header())
        episode = run_episode(
            world,
            lambda state, _: plan_for_arm(planner, problem, options.arm, state, options.seed, options.planner_options,
                                          noise_seed=options.seed),
            horizon=problem.horizon,
            replan=options.replan,
            stop_at_mismatch=options.stop_at_mismatch,
            on_step=lambda step: log(_row(step.record)),
            on_late=lambda step: log(_late_row(step.record)),
            on_replan=lambda steps: log(f"replanning from the physical state after step {steps - 1} ...", file=sys.stderr),
        )
        executor = world.executor
        if episode.stop in FAILURES:
            log(f"stopped: {episode.reason}", file=sys.stderr)
        rendering = executor.timing.observer
        if recorder is not None:
            log(f"finishing the video ({recorder.frames} frames) ...", file=sys.stderr)
            started = time.perf_counter()
            recorder.close()
            rendering += time.perf_counter() - started
    except BaseException:
        if recorder is not None:
            recorder.abort()  # its files go with the staging directory; no renderer may still write there
        raise
    records = [step.record for step in episode.steps]
    return RunResult(
        options=options,
        problem=problem,
        records=records,
        goal_reached=episode.goal_reached or (not records and problem.initial.goal_reached()),
        goal_reached_in_physics=_goal_in_physics(problem, executor),
        planning_seconds=episode.planning_seconds,
        physics_seconds=executor.timing.physics,
        rendering_seconds=rendering,
        sim_seconds=executor.timing.sim,
        plans=[{"planner": p.planner or options.plan, "from_step": p.from_step, "steps": p.steps, "seconds": p.seconds,
                "info": p.info, "error": p.error} for p in episode.plans],
        stopped_because=episode.reason,
        video=recorder.video if recorder is not None else None,
        stop=episode.stop.value,
    )


def _goal_in_physics(problem: Problem, executor: Executor) -> bool:
    values = read_fluents(executor.scene, executor.data)
    return any(all(values[f"on-shelf({c}, {s})"] for c in problem.cans) for s in problem.shelves)


def _header() -> str:
    return f"{'step':>4}  {'action':<24} {'outcome':<22} {'arm x':>6} {'arm y':>6}  {'shelf':<6} {'holding':<8} mirror"


def _row(record: StepRecord) -> str:
    p = record.predicted
    shelf = next((k[len("working-shelf("):-1] for k, v in p.items() if k.startswith("working-shelf(") and v), "?")
    held = next((k[len("holding("):-1] for k, v in p.items() if k.startswith("holding(") and v), "-")
    verdict = "agreed" if record.consistent else f"DISAGREED: {_disagreements(record.mismatches)}"
    return (
        f"{record.step:>4}  {record.action:<24} {record.outcome:<22} {p['x_position_a']:>6.2f} {p['y_position_a']:>6.2f}  "
        f"{shelf:<6} {held:<8} {verdict}"
    )


def _late_row(record: StepRecord) -> str:
    """The follow-up line of a step that physics disagreed with after its row was printed."""
    late = [m for m in record.mismatches if m.when == "before replanning"]
    return f"{record.step:>4}  {'(physics read again before replanning)':<78} DISAGREED: {_disagreements(late)}"


def _disagreements(mismatches: Sequence[Mismatch]) -> str:
    return "; ".join(
        f"{m.fluent} predicted {m.predicted:.3g} physics {m.physical:.3g}" if not isinstance(m.predicted, (bool, np.bool_))
        else f"{m.fluent} predicted {bool(m.predicted)} physics {bool(m.physical)}"
        for m in mismatches
    )


def summary(result: RunResult) -> str:
    """The lines printed after the table."""
    records = result.records
    consistent = sum(r.consistent for r in records)
    return "\n".join([
        f"goal reached: {_yes(result.goal_reached)} (in physics: {_yes(result.goal_reached_in_physics)}); stopped because {result.stopped_because}",
        f"steps: {len(records)}; mirror agreed at {consistent}/{len(records)}"
        + (f" ({100 * consistency_rate(records):.1f} %)" if records else ""),
        f"wall time: planning {result.planning_seconds:.2f} s, physics {result.physics_seconds:.2f} s "
        f"({result.sim_seconds:.1f} s simulated), rendering {result.rendering_seconds:.2f} s",
    ])


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def report(result: RunResult) -> dict[str, Any]:
    """report.json's content."""
    o = result.options
    return {
        "instance": str(result.problem.instance_path),
        "instance_name": result.problem.name,
        "domain": str(result.problem.domain_path),
        "planner": o.plan,
        "arm": o.arm,
        "seed": o.seed,
        "replan": o.replan,
        "planner_options": o.planner_options,
        "goal_reached": result.goal_reached,
        "goal_reached_in_physics": result.goal_reached_in_physics,
        "success": result.success,
        "stopped_because": result.stopped_because,
        "stop": result.stop,
        "steps": len(result.records),
        "consistent_steps": sum(r.consistent for r in result.records),
        "consistency_rate": consistency_rate(result.records) if result.records else None,  # no rate over no steps
        "wall_seconds": {
            "planning": result.planning_seconds,
            "physics": result.physics_seconds,
            "rendering": result.rendering_seconds,
        },
        "simulated_seconds": result.sim_seconds,
        "plans": result.plans,
        "video": str(result.video.name) if result.video else None,
        "records": [
            {
                "step": r.step,
                "action": r.action,
                "outcome": r.outcome,
                "consistent": r.consistent,
                "settled": r.settled,
                "sim_seconds": r.sim_seconds,
                "goal_reached": r.goal_reached,
                "mismatches": [
                    {"fluent": m.fluent, "predicted": m.predicted, "physical": m.physical, "when": m.when} for m in r.mismatches
                ],
                "predicted": r.predicted,
                "physical": r.physical,
            }
            for r in result.records
        ],
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command; 0 when the goal is reached and the mirror always agreed, 1 when not, 2 on bad input,
    130 when interrupted. The output directory changes only when a run completes."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if "-h" in argv or "--help" in argv:
        print(help_text(argv))
        return 0
    with interrupts.catch_interrupts():
        return _main(argv)


def _main(argv: list[str]) -> int:
    output = None
    try:
        options = parse_args(argv)
        output = OutputDir.prepare(options.out, ARTIFACTS if options.render else ("report.json",))
        # The run writes into the staging directory; the previous run's files stay until it is done.
        result = execute(replace(options, out=output.staging))
        print(summary(result))
        write_json(output.staging / "report.json", report(result))
        with interrupts.deferred():
            # A Ctrl-C that a library swallowed (JAX's garbage-collector callback) still stops the run here.
            interrupts.check()
            replaced = output.commit()
    except BaseException as error:
        with interrupts.deferred():
            if output is not None:
                output.discard()
        if isinstance(error, TampError):
            return _bad_input(error)
        if isinstance(error, OSError):
            print(f"error: {error.filename or ''}: {error.strerror or error}", file=sys.stderr)
            return 1
        if isinstance(error, RendererError):
            print(f"error: {error}", file=sys.stderr)
            return 1
        if isinstance(error, KeyboardInterrupt):
            where = f"; {options.out} is as the previous run left it" if output is not None else ""
            print(f"interrupted{where}", file=sys.stderr)
            return 130
        raise
    if replaced:
        print(f"replaced the previous run's {', '.join(replaced)} in {options.out}", file=sys.stderr)
    written = [options.out / "report.json"] + ([options.out / result.video.name] if result.video else [])
    print(f"wrote {' and '.join(str(p) for p in written)}", file=sys.stderr)
    return 0 if result.success else 1


def _bad_input(error: TampError) -> int:
    """Prints the error and returns the bad-input status."""
    print(f"error: {error}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
