"""`python -m tamp_mj.rl train|evaluate|report key=value ...`: the reinforcement-learning baseline's command line."""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path
from typing import Sequence

os.environ.setdefault("MUJOCO_GL", "egl")  # the physics environment renders nothing here, but MuJoCo may load GL

from tamp_mj.errors import TampError, UsageError  # noqa: E402

USAGE = """usage:
  python -m tamp_mj.rl train    [instance=2] [domain=deterministic] [algo=ppo|dqn] [steps=200000] [shaped=1.0] [seed=0] [out=runs/rl]
  python -m tamp_mj.rl evaluate [the run's keys above] [seeds=20] [worlds=symbolic,physics] [domains=deterministic,stochastic]
  python -m tamp_mj.rl report   [out=runs/rl] [png=docs/rl/learning_curves.png]"""

RUN_KEYS = {"instance", "domain", "algo", "steps", "shaped", "seed", "out"}
KEYS = {"train": RUN_KEYS, "evaluate": RUN_KEYS | {"seeds", "worlds", "domains"}, "report": {"out", "png"}}


def parse(argv: Sequence[str]) -> tuple[str, dict[str, str]]:
    """The command and its key=value options; UsageError names an unknown command or key."""
    if not argv:
        raise UsageError("command", f"missing; {USAGE}")
    command, values = argv[0], {}
    if command not in KEYS:
        raise UsageError("command", f"must be train, evaluate or report, got {command!r}")
    for arg in argv[1:]:
        key, sep, value = arg.partition("=")
        if not sep or key not in KEYS[command]:
            raise UsageError(key, f"not an option of {command}; {' '.join(sorted(KEYS[command]))} are")
        values[key] = value
    return command, values


def _number(values: dict[str, str], key: str, default: str, kind: type, minimum: float) -> int | float:
    text = values.get(key, default)
    try:
        value = kind(text)
    except ValueError:
        raise UsageError(key, f"must be {'an integer' if kind is int else 'a number'}, got {text!r}") from None
    if not (math.isfinite(value) and value >= minimum):
        raise UsageError(key, f"must be a finite number of at least {minimum}, got {text!r}")
    return value


def run_config(values: dict[str, str]):
    """The RunConfig the options name."""
    from tamp_mj.rl.train import RunConfig

    return RunConfig(
        instance=values.get("instance", "2"),
        domain=values.get("domain", "deterministic"),
        algo=values.get("algo", "ppo"),
        steps=int(_number(values, "steps", "200000", int, 1)),
        shaped=float(_number(values, "shaped", "1.0", float, 0.0)),
        seed=int(_number(values, "seed", "0", int, 0)),
        out=Path(values.get("out", "runs/rl")),
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Runs a command; 0 on success, 2 on bad input (a one-line error naming the option)."""
    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] in ("-h", "--help", "help"):
        print(USAGE)
        return 0
    try:
        command, values = parse(args)
        if command == "train":
            from tamp_mj.rl.train import train

            config = run_config(values)
            summary = train(config)
            print(json.dumps({k: summary[k] for k in ("wall_seconds", "steps_per_second", "episodes", "training_successes")}))
            print(f"wrote {config.folder}/model.zip, curve.png, curve.json and train.json", file=sys.stderr)
        elif command == "evaluate":
            from tamp_mj.rl.evaluate import evaluate, table

            config = run_config(values)
            seeds = int(_number(values, "seeds", "20", int, 1))
            worlds = values.get("worlds", "symbolic,physics").split(",")
            domains = values.get("domains", "deterministic,stochastic").split(",")
            result = evaluate(config, seeds, worlds, domains)
            print(table([result]))
            print(f"wrote {config.folder}/evaluation.json", file=sys.stderr)
        else:
            from tamp_mj.rl.report import report

            print(report(Path(values.get("out", "runs/rl")), Path(values.get("png", "docs/rl/learning_curves.png"))))
    except TampError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
