"""JaxPlan settings: a checked-in .cfg file in JaxPlan's own format, with per-run overrides."""

from __future__ import annotations

import ast
import configparser
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from tamp_mj.errors import PlanningError, TampError
from tamp_mj.planners.options import Option, boolean, integer, real, text

CONFIG_DIR = Path(__file__).resolve().parents[3] / "configs"


def _optax_optimizer(name: str) -> None:
    import optax  # only a check that uses it pays for the import

    if not callable(getattr(optax, name, None)) or name.startswith("_"):
        raise ValueError(f"optax has no optimizer {name!r} (adam, sgd, rmsprop, adamw, ...)")


# Each setting a caller may override: the option's name, the settings field it sets, its type and range.
_SETTINGS: dict[str, tuple[str, Option]] = {
    "weight": ("weight", real("the fuzzy logic's sigmoid weight", above=0)),
    "lr": ("learning_rate", real("the optimiser's learning rate", above=0)),
    "learning_rate": ("learning_rate", real("the same as lr", above=0)),
    "optimizer": ("optimizer", text("an optax optimiser: adam, sgd, rmsprop, ...", check=_optax_optimizer)),
    "epochs": ("epochs", integer("optimisation iterations", minimum=1, maximum=10_000_000)),
    "batch": ("batch_size", integer("rollouts per training batch", minimum=1, maximum=65_536)),
    "batch_size": ("batch_size", integer("the same as batch", minimum=1, maximum=65_536)),
    "horizon": ("horizon", integer("the plan's length in steps", minimum=1, maximum=100_000)),
    "pgpe": ("pgpe", boolean("JaxPlan's zeroth-order PGPE updates")),
    "ste": ("straight_through", boolean("straight-through estimators in the relaxation")),
    "train_seconds": ("train_seconds", real("stop optimising after this many seconds", above=0)),
    "surrogate": ("surrogate", boolean("plan on the domain's dense surrogate reward")),
    "max_nondef": ("max_nondef_actions", integer(
        "0 keeps the instance's limit; k > 0: the compiler sees max-nondef-actions = k", minimum=0)),
    "max_nondef_actions": ("max_nondef_actions", integer("the same as max_nondef", minimum=0)),
}

SETTING_OPTIONS: dict[str, Option] = {
    "config": text("a .cfg in configs/ (by name) or a path", check=lambda name: load_settings(name)),
    **{name: option for name, (_, option) in _SETTINGS.items()},
}
"""The settings as planner options, checked before a planner runs."""


@dataclass(frozen=True)
class JaxPlanSettings:
    """What a JaxPlan run is: relaxation, plan or policy, optimiser and budget."""

    weight: float
    learning_rate: float
    optimizer: str
    epochs: int
    batch_size: int
    horizon: int
    pgpe: bool
    straight_through: bool
    train_seconds: float
    policy: str = "JaxStraightLinePlan"
    policy_kwargs: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    surrogate: bool = False
    # 0 keeps the instance's own limit (pos-inf); k > 0 has the compiler see max-nondef-actions = k.
    max_nondef_actions: int = 0

    def compiler_kwargs(self) -> dict[str, Any]:
        """The compiler's keyword arguments: the fuzzy-logic weight and the straight-through switches."""
        ste = self.straight_through
        return {
            "sigmoid_weight": self.weight,
            "use_sigmoid_ste": ste,
            "use_tanh_ste": ste,
            "use_if_else_ste": ste,
            "use_logic_ste": ste,
            "print_warnings": False,
        }

    def compile_key(self) -> tuple:
        """What the compiled planner depends on: everything except the budget."""
        return (
            self.weight, self.learning_rate, self.optimizer, self.batch_size, self.horizon,
            self.pgpe, self.straight_through, self.policy, tuple(sorted(self.policy_kwargs.items())),
            self.surrogate, self.max_nondef_actions,
        )

    def with_options(self, options: Mapping[str, Any]) -> "JaxPlanSettings":
        """These settings with the recognised keys of `options` applied."""
        changes = {}
        for key, value in options.items():
            if key in _SETTINGS:
                field, option = _SETTINGS[key]
                changes[field] = option.parse(key, value)
        return dataclasses.replace(self, **changes)


def config_path(name: str | Path) -> Path:
    """A config file by path, or by name in configs/ ('jaxplan_paper' or 'jaxplan_paper.cfg')."""
    path = Path(name)
    if path.is_file():
        return path
    candidate = CONFIG_DIR / (path.name if path.suffix == ".cfg" else f"{path.name}.cfg")
    if candidate.is_file():
        return candidate
    raise PlanningError(f"no JaxPlan config {name!r}; configs/ has {sorted(p.stem for p in CONFIG_DIR.glob('*.cfg'))}")


SECTIONS = ("Compiler", "Planner", "Optimize")
"""The sections of pyRDDLGym-jax's .cfg format that every config must have."""

_REQUIRED = object()


class _Config:
    """A parsed .cfg file whose settings are read one at a time, each error naming the file, section and key."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise self.error("is not a text file (not UTF-8); a JaxPlan config is a .cfg file") from None
        except OSError as error:
            raise self.error(f"cannot be read: {error.strerror or error}") from None
        self.parser = configparser.RawConfigParser()
        self.parser.optionxform = str
        try:
            self.parser.read_string(text, source=str(path))
        except configparser.MissingSectionHeaderError as error:
            raise self.error(f"not a JaxPlan .cfg file: line {error.lineno} comes before any [section] header") from None
        except configparser.Error as error:
            raise self.error(" ".join(str(error).split())) from None
        missing = [name for name in SECTIONS if not self.parser.has_section(name)]
        if missing:
            raise self.error(f"missing section {', '.join(f'[{name}]' for name in missing)}; a JaxPlan config has {', '.join(f'[{name}]' for name in SECTIONS)}")

    def error(self, reason: str) -> PlanningError:
        return PlanningError(f"{self.path}: {reason}")

    def get(self, section: str, key: str, default: Any = _REQUIRED) -> Any:
        """The setting as a Python literal; PlanningError if it is missing (with no default) or not a literal."""
        if not self.parser.has_option(section, key):
            if default is _REQUIRED:
                raise self.error(f"[{section}] {key}: missing setting")
            return default
        raw = self.parser.get(section, key)
        try:
            return ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            raise self.error(f"[{section}] {key}: not a Python literal: {raw!r}") from None

    def typed(self, section: str, key: str, kind: type, default: Any = _REQUIRED) -> Any:
        """The setting as `kind` (bool only from True or False); PlanningError naming it otherwise."""
        value = self.get(section, key, default)
        if kind in (bool, str, dict) and isinstance(value, kind):
            return value
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if kind is float and number or kind is int and isinstance(value, int) and not isinstance(value, bool):
            return kind(value)
        raise self.error(f"[{section}] {key}: must be {'a ' + kind.__name__ if kind is not int else 'an int'}, got {value!r}")


def load_settings(name: str | Path) -> JaxPlanSettings:
    """Reads and checks a .cfg file in pyRDDLGym-jax's format ([Compiler], [Planner], [Optimize]);
    PlanningError naming the file, and the section and setting where one is at fault."""
    config = _Config(config_path(name))
    ste = {config.typed("Compiler", k, bool, True) for k in ("use_sigmoid_ste", "use_tanh_ste", "use_if_else_ste")}
    if len(ste) != 1:
        raise config.error(f"[Compiler] the straight-through switches must all agree, got {sorted(ste)}")
    optimizer_kwargs = config.typed("Planner", "optimizer_kwargs", dict)
    if "learning_rate" not in optimizer_kwargs:
        raise config.error("[Planner] optimizer_kwargs: missing learning_rate")
    settings = JaxPlanSettings(
        weight=config.typed("Compiler", "sigmoid_weight", float),
        learning_rate=optimizer_kwargs["learning_rate"],
        optimizer=config.typed("Planner", "optimizer", str),
        epochs=config.typed("Optimize", "epochs", int),
        batch_size=config.typed("Planner", "batch_size_train", int),
        horizon=config.typed("Planner", "rollout_horizon", int),
        pgpe=config.get("Planner", "pgpe", "GaussianPGPE") is not None,
        straight_through=ste.pop(),
        train_seconds=config.typed("Optimize", "train_seconds", float, 120.0),
        policy=config.typed("Planner", "method", str, "JaxStraightLinePlan"),
        policy_kwargs=config.typed("Planner", "method_kwargs", dict, {}),
        surrogate=config.typed("tamp_mj", "surrogate", bool, False),
        max_nondef_actions=config.typed("tamp_mj", "max_nondef_actions", int, 0),
    )
    # Each value is held to the range of the option that overrides it.
    where = {
        "weight": "[Compiler] sigmoid_weight", "learning_rate": "[Planner] optimizer_kwargs learning_rate",
        "optimizer": "[Planner] optimizer", "epochs": "[Optimize] epochs", "batch_size": "[Planner] batch_size_train",
        "horizon": "[Planner] rollout_horizon", "train_seconds": "[Optimize] train_seconds",
        "max_nondef_actions": "[tamp_mj] max_nondef_actions",
    }
    option_of = {}
    for option, (field, check) in _SETTINGS.items():
        option_of.setdefault(field, (option, check))
    for field, setting in where.items():
        option, check = option_of[field]
        try:
            check.parse(option, getattr(settings, field))
        except TampError as error:
            raise config.error(f"{setting}: {getattr(error, 'reason', error)}") from None
    return settings
