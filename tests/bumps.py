"""A bump between two steps: a can pushed in physics after a step was checked, before the next one is predicted."""

from __future__ import annotations

import mujoco

from tamp_mj.executor import Executor


def push(executor: Executor, can: str, units: float) -> None:
    """Moves a can in x, as a bump between two steps would."""
    address = executor.model.jnt_qposadr[executor.model.joint(f"can_{can}").id]
    executor.data.qpos[address] += units * executor.scene.layout.scale
    mujoco.mj_forward(executor.model, executor.data)


def bumped_before_replanning(after_steps: int, units: float = 2.0) -> type[Executor]:
    """An executor whose can c1 is pushed `units` in x once, just before the resync after `after_steps` steps."""

    class BumpedOnce(Executor):
        bumped = False

        def resync(self):
            if not BumpedOnce.bumped and len(self.records) == after_steps:
                BumpedOnce.bumped = True
                push(self, "c1", units)
            return super().resync()

    return BumpedOnce
