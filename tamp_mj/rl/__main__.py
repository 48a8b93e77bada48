"""`python -m tamp_mj.rl train|evaluate|report key=value ...`: the reinforcement-learning baseline's command line."""

from __future__ import annotations

import json
import sys
from dataclasses import fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

from tamp_mj import interrupts
from tamp_mj.errors import TampError, UsageError
from tamp_mj.planners.options import Option, choice, integer, real, text
from tamp_mj.rl.algorithms import HYPERPARAMETERS
from tamp_mj.rddl_files import DOMAINS

if TYPE_CHECKING:
    from tamp_mj.rl.train import RunConfig

USAGE = """usage:
  python -m tamp_mj.rl train    [instance=2] [domain=deterministic] [algo=ppo|dqn|ppo-jax] [steps=200000] [shaped=1.0] [seed=0] [out=runs/rl]
  python -m tamp_mj.rl evaluate [the run's keys above] [seeds=20] [worlds=symbolic,physics] [domains=deterministic,stochastic]
  python -m tamp_mj.rl report   [out=runs/rl] [png=docs/rl/learning_curves.png]"""

MAX_SEED = 2**32 - 1
"""NumPy's global seed, which Stable-Baselines3 sets from the run's seed, takes 32 bits."""


def _folder(value: str) -> None:
    if not value.strip():
        raise ValueError("must name a folder")


RUN_OPTIONS: dict[str, Option] = {
    "instance": text("0..3 (the paper's instances) or the path of an instance file"),
    "domain": text(f"{', '.join(DOMAINS)} or the path of a domain file"),
    "algo": choice("the learner", *HYPERPARAMETERS, "ppo-jax"),
    "steps": integer("training steps", minimum=1),
    "shaped": real("the scale of the shaped reward (0: the domain's reward alone)", minimum=0.0),
    "seed": integer("the learner's and the environments' seed", minimum=0, maximum=MAX_SEED),
    "out": text("the folder that holds one folder per run", check=_folder),
    "entropy": real("PPO-jax's entropy coefficient", minimum=0.0),
}
"""The options that name a run: RunConfig's fields."""

COMMANDS: dict[str, dict[str, Option]] = {
    "train": RUN_OPTIONS,
    "evaluate": {
        **RUN_OPTIONS,
        "seeds": integer("evaluation episodes per world and domain", minimum=1),
        "worlds": text("comma-separated: symbolic, physics"),
        "domains": text("comma-separated domains to evaluate in"),
    },
    "report": {"out": RUN_OPTIONS["out"], "png": text("the figure of every run's learning curve", check=_folder)},
}
"""Each command's options, typed and checked as the planners' options are (tamp_mj.planners.options)."""


def parse(argv: Sequence[str]) -> tuple[str, dict[str, Any]]:
    """The command and its key=value options, typed; UsageError names an unknown command, an unknown key or a bad value."""
    if not argv:
        raise UsageError("command", f"missing; {USAGE}")
    command, values = argv[0], {}
    if command not in COMMANDS:
        raise UsageError("command", f"must be train, evaluate or report, got {command!r}")
    options = COMMANDS[command]
    for arg in argv[1:]:
        key, sep, value = arg.partition("=")
        if not sep or key not in options:
            raise UsageError(key, f"not an option of {command}; {' '.join(sorted(options))} are")
        if key in values:
            raise UsageError(key, "given twice")
        values[key] = options[key].parse(key, value)
    return command, values


def run_config(values: dict[str, Any]) -> RunConfig:
    """The RunConfig the options name; RunConfig's defaults for the ones not given."""
    from tamp_mj.rl.train import RunConfig

    given = {f.name: values[f.name] for f in fields(RunConfig) if f.name in values}
    if "out" in given:
        given["out"] = Path(given["out"])
    return RunConfig(**given)


def help_text() -> str:
    """Usage and every command's options."""
    lines = [USAGE, "", "options:"]
    every = {name: option for options in COMMANDS.values() for name, option in options.items()}
    width = max(len(name) for name in every)
    lines += [f"  {name:<{width}}  {option.describe():<22} {option.help}" for name, option in every.items()]
    lines += ["", "exit status: 0 done, 1 a file could not be read or written, 2 bad input, 130 interrupted"]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Runs a command; 0 on success, 2 on bad input, 1 when a file cannot be written (a one-line error either
    way), 130 on Ctrl-C."""
    args = list(sys.argv[1:] if argv is None else argv)
    if args and (args[0] in ("-h", "--help", "help") or any(a in ("-h", "--help") for a in args[1:])):
        print(help_text())
        return 0
    try:
        command, values = parse(args)
        if command == "train":
            from tamp_mj.rl.train import train

            config = run_config(values)
            summary = train(config)
            print(json.dumps({k: summary[k] for k in ("wall_seconds", "steps_per_second", "episodes", "training_successes")}))
            model = "model.msgpack, policy.json" if config.algo == "ppo-jax" else "model.zip"
            print(f"wrote {config.folder}/{model}, curve.png, curve.json and train.json", file=sys.stderr)
        elif command == "evaluate":
            from tamp_mj.rl.evaluate import evaluate, table

            config = run_config(values)
            worlds = values.get("worlds", "symbolic,physics").split(",")
            domains = values.get("domains", "deterministic,stochastic").split(",")
            result = evaluate(config, values.get("seeds", 20), worlds, domains)
            print(table([result]))
            print(f"wrote {config.folder}/evaluation.json", file=sys.stderr)
        else:
            from tamp_mj.rl.report import report
            from tamp_mj.rl.train import RunConfig

            print(report(Path(values.get("out", RunConfig.out)), Path(values.get("png", "docs/rl/learning_curves.png"))))
    except TampError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"error: {error.filename or ''}: {error.strerror or error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("\ninterrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    with interrupts.catch_interrupts():  # ppo-jax trains in JAX, whose gc callback would swallow a Ctrl-C
        status = main()
    sys.exit(status)
