"""What every planner returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from tamp_mj.actions import Action


@dataclass
class PlanResult:
    """A plan (one Action per step), the time spent making it, and planner-specific details."""

    planner: str
    actions: list[Action]
    plan_seconds: float
    info: dict[str, Any] = field(default_factory=dict)
