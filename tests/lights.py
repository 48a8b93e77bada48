"""A domain without real actions for the planner's tests: lights that each flip, all of them on is the goal."""

from __future__ import annotations

from pathlib import Path

from tamp_mj.planners.tamp.task import Task

DOMAIN = """
domain lights {
    requirements = { reward-deterministic };
    types { light : object; };
    pvariables {
        on(light)   : { state-fluent, bool, default = false };
        flip(light) : { action-fluent, bool, default = false };
    };
    cpfs { on'(?l) = if (flip(?l)) then ~on(?l) else on(?l); };
    reward = if (forall_{?l : light} [on'(?l)]) then 1.0 else 0.0;
}
"""

INSTANCE = """
non-fluents lights_nf {{ domain = lights; objects {{ light : {{{lights}}}; }}; }}
instance lights_inst {{
    domain = lights; non-fluents = lights_nf;
    init-state {{ on(a) = true; }};
    max-nondef-actions = pos-inf; horizon = 10; discount = 1.0;
}}
"""


def lights_task(folder: Path, lights: str) -> Task:
    """The lights task with one light per letter of `lights` (light a starts on), its files written into `folder`."""
    (folder / "lights.rddl").write_text(DOMAIN)
    (folder / "lights_inst.rddl").write_text(INSTANCE.format(lights=", ".join(lights)))
    return Task.load(folder / "lights.rddl", folder / "lights_inst.rddl")
