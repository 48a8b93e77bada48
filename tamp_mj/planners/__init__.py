"""Planners for can_storage: each returns a PlanResult for a problem and a start state."""

from tamp_mj.planners.base import PlanResult

__all__ = ["PlanResult"]
