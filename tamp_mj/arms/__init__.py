"""The arms that can execute a plan: a family behind one protocol (base.py), a .py beside each arm's .xml."""

from __future__ import annotations

from tamp_mj.arms.base import Arm

ARMS = ("gantry", "jaco")
"""Every arm's name, as `arm=` takes it."""

DEFAULT_ARM = "gantry"
"""The arm a scene, an executor and the physics environment get unless told otherwise: the gantry, whose geometry
is the domain's own and whose plans take about half the Jaco's wall time (0.51 of it cold, benchmarks/physics_arms.py)."""

RUN_ARM = "jaco"
"""The arm `python -m tamp_mj.run` executes plans with unless told otherwise: the real arm."""


def get_arm(name: str) -> Arm:
    """The arm called `name`; ValueError naming the choices for any other."""
    if name == "gantry":
        from tamp_mj.arms.gantry import Gantry

        return Gantry()
    if name == "jaco":
        from tamp_mj.arms.jaco import Jaco

        return Jaco()
    raise ValueError(f"arm: unknown arm {name!r}; choose one of {', '.join(ARMS)}")
