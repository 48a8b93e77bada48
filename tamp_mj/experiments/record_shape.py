"""The shape of a run's record that the report reads: which fields a spec and a result must have, and their types."""

from __future__ import annotations

from typing import Any

SPEC_FIELDS = {"planner": str, "domain": str, "instance": int, "seed": int}
"""Fields of every spec."""

PAPER_FIELDS = {"weight": float, "lr": float}
"""Fields of a jaxplan-paper spec besides SPEC_FIELDS."""

PHYSICS_FIELDS = {"goal_reached": bool, "consistent_steps": int, "steps": int}
"""Fields of a result's `physics` part (a plan executed in physics)."""

_TYPE_NAMES = {str: "text", int: "an integer", float: "a number", bool: "true or false", dict: "a JSON object"}


def _is(value: Any, kind: type) -> bool:
    """Whether a JSON value has `kind`; true and false are no numbers, an integer is a number."""
    if kind in (int, float) and isinstance(value, bool):
        return False
    return isinstance(value, (int, float) if kind is float else kind)


def _fields(part: dict[str, Any], prefix: str, wanted: dict[str, type]) -> tuple[str, str] | None:
    for name, kind in wanted.items():
        if name not in part:
            return f"{prefix}.{name}", "missing"
        if not _is(part[name], kind):
            return f"{prefix}.{name}", f"must be {_TYPE_NAMES[kind]}, got {part[name]!r}"
    return None


def record_problem(record: Any) -> tuple[str, str] | None:
    """The first field of `record` the report cannot read, and why; None for a run's record."""
    if not isinstance(record, dict):
        return "record", f"must be a JSON object with spec and result, got {type(record).__name__}"
    for part in ("spec", "result"):
        if not isinstance(record.get(part), dict):
            return part, "missing" if part not in record else f"must be a JSON object, got {record[part]!r}"
    spec, result = record["spec"], record["result"]
    wanted = {**SPEC_FIELDS, **(PAPER_FIELDS if spec.get("planner") == "jaxplan-paper" else {})}
    if "replan" in spec:
        wanted["replan"] = int
    elif spec.get("planner") == "jaxplan-guided":
        wanted["init"] = str
    problem = _fields(spec, "spec", wanted)
    if problem or "error" in result:
        return problem
    problem = _fields(result, "result", {"success": bool, "steps": float})
    if problem or "physics" not in result:
        return problem
    if not isinstance(result["physics"], dict):
        return "result.physics", f"must be a JSON object, got {result['physics']!r}"
    return _fields(result["physics"], "result.physics", PHYSICS_FIELDS)
