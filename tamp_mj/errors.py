"""Typed exceptions raised by tamp_mj."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping


def _shown(text: str) -> str:
    """User-given text as a message shows it: quoted if it holds line breaks or other unprintable characters, so an error stays one line."""
    return text if text.isprintable() else repr(text)


class TampError(Exception):
    """Base class of every error tamp_mj raises on purpose."""


class InstanceError(TampError):
    """A domain or instance file that is malformed or describes an impossible world."""

    def __init__(self, path: str | Path, field: str, reason: str) -> None:
        self.path = Path(path)
        self.field = field
        self.reason = reason
        super().__init__(f"{_shown(str(self.path))}: {field}: {reason}")


class StateError(TampError):
    """A set of fluent values that is no valid symbolic state."""


class PreconditionError(TampError):
    """An action whose preconditions do not hold in the state it is applied to."""

    def __init__(self, step: int, action: str, reason: str) -> None:
        self.step = step
        self.action = action
        self.reason = reason
        super().__init__(f"step {step}: {_shown(action)}: {reason}")


class PlanningError(TampError):
    """A planner that cannot produce a plan for the problem it was given."""

    def __init__(self, message: str, info: Mapping[str, Any] | None = None) -> None:
        self.info = dict(info or {})
        """What the failed call measured (search statistics, seconds), as a PlanResult's info holds it."""
        super().__init__(message)


class PhysicsError(TampError):
    """A physics simulation that became unstable or left the modelled world."""


class RendererError(RuntimeError):
    """A renderer process that ended without finishing its video: a fault of the machine or of OpenGL, not of the input."""


class UsageError(TampError):
    """A command-line option that is unknown or has a value the command cannot use."""

    def __init__(self, field: str, reason: str) -> None:
        self.field = field
        self.reason = reason
        super().__init__(f"{_shown(field)}: {reason}")


class PlannerUnavailable(TampError):
    """A planner that is registered but cannot be loaded (not written yet, or a dependency missing)."""

    def __init__(self, name: str, reason: str) -> None:
        self.name = name
        self.reason = reason
        super().__init__(f"planner {name!r}: {reason}")


class RunsLost(TampError):
    """A sweep whose worker processes died on some runs: the rest are recorded, the lost ones are not."""

    def __init__(self, path: str | Path, recorded: int, reason: str) -> None:
        self.path = Path(path)
        self.recorded = recorded
        self.reason = reason
        super().__init__(f"{self.path}: {reason}; {recorded} other runs recorded, run the sweep again to retry the lost ones")


class RecordError(TampError):
    """A line of a sweep's results file that is JSON but no record of a run: the report cannot read it."""

    def __init__(self, path: str | Path, line: int, field: str, reason: str) -> None:
        self.path = Path(path)
        self.line = line
        self.field = field
        self.reason = reason
        super().__init__(f"{_shown(str(self.path))}:{line}: {field}: {reason}")
