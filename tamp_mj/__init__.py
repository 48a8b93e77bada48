"""tamp_mj: task-and-motion planning on RDDL, mirrored in MuJoCo."""

from tamp_mj.errors import (
    InstanceError,
    PhysicsError,
    PlanningError,
    PreconditionError,
    StateError,
    TampError,
)
from tamp_mj.problem import Problem, load_problem
from tamp_mj.simulator import Simulator
from tamp_mj.symbolic_state import CanState, SymbolicState

__all__ = [
    "CanState",
    "InstanceError",
    "PhysicsError",
    "PlanningError",
    "PreconditionError",
    "Problem",
    "Simulator",
    "StateError",
    "SymbolicState",
    "TampError",
    "load_problem",
]
