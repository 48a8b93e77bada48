"""tamp_mj: task-and-motion planning on RDDL, mirrored in MuJoCo."""

import importlib
import os

# MuJoCo picks its GL backend when it is first imported, and loading a problem imports it (the arms' limits):
# off-screen EGL needs no display, so it is the default of every entry point; a user's own choice (glfw, osmesa) wins.
os.environ.setdefault("MUJOCO_GL", "egl")

_HOMES = {
    "InstanceError": "tamp_mj.errors",
    "PhysicsError": "tamp_mj.errors",
    "PlanningError": "tamp_mj.errors",
    "PreconditionError": "tamp_mj.errors",
    "StateError": "tamp_mj.errors",
    "TampError": "tamp_mj.errors",
    "Problem": "tamp_mj.problem",
    "load_problem": "tamp_mj.problem",
    "Simulator": "tamp_mj.simulator",
    "CanState": "tamp_mj.symbolic_state",
    "SymbolicState": "tamp_mj.symbolic_state",
}
"""The module each name of the package's own is defined in: imported when the name is first used, so that a
process that needs one module of the package (the renderer process) does not load pyRDDLGym."""

__all__ = sorted(_HOMES)


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module 'tamp_mj' has no attribute {name!r}")
    return getattr(importlib.import_module(_HOMES[name]), name)
