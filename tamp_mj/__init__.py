"""tamp_mj: task-and-motion planning on RDDL, mirrored in MuJoCo."""

import os

# MuJoCo picks its GL backend when it is first imported, and loading a problem imports it (the arms' limits):
# off-screen EGL needs no display, so it is the default of every entry point; a user's own choice (glfw, osmesa) wins.
os.environ.setdefault("MUJOCO_GL", "egl")

from tamp_mj.errors import (  # noqa: E402
    InstanceError,
    PhysicsError,
    PlanningError,
    PreconditionError,
    StateError,
    TampError,
)
from tamp_mj.problem import Problem, load_problem  # noqa: E402
from tamp_mj.simulator import Simulator  # noqa: E402
from tamp_mj.symbolic_state import CanState, SymbolicState  # noqa: E402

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
