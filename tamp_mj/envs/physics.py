"""`tamp_mj/CanStoragePhysics-v0`: the same spaces, each step enacted in MuJoCo and observed through the abstraction."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from tamp_mj.arms import DEFAULT_ARM, get_arm
from tamp_mj.envs.can_storage import CanStorageEnv
from tamp_mj.episode import ExecutorWorld, World, WorldStep
from tamp_mj.errors import PhysicsError, StateError

if TYPE_CHECKING:
    from tamp_mj.render.view import SceneView


class CanStoragePhysicsEnv(CanStorageEnv):
    """Each step is predicted by the RDDL simulator, enacted by the executor and read back from physics.

    The observation is what the abstraction reads from MuJoCo (clipped into the observation space),
    and the next step is predicted from there (the executor's resync). `info['mirror']` holds the
    step's verdict: whether physics agreed with the prediction, when the step was checked and when
    physics was read again to predict the next one, and, if not, each fluent that differed. A
    physics blow-up or a physical state that is no symbolic state (a fallen can) ends the episode
    by truncation, with the reason in `info['error']`. `arm=` picks the arm (tamp_mj.arms.ARMS). `render_mode='rgb_array'` gives the
    off-screen MuJoCo frame (MUJOCO_GL=egl without a display)."""

    def __init__(self, *args: Any, arm: str = DEFAULT_ARM, **kwargs: Any) -> None:
        get_arm(arm)  # an unknown arm fails here, naming the choices
        self.arm = arm
        super().__init__(*args, **kwargs)
        self._view: SceneView | None = None

    def _make_world(self) -> World:
        return ExecutorWorld.build(self.problem, arm=self.arm)

    def step(self, action: dict) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One step in physics; a blow-up truncates the episode and says why in info['error']."""
        try:
            return super().step(action)
        except PhysicsError as error:
            self._steps += 1
            info = {**self._info(), "error": f"physics failed: {error}"}
            return self.observations.encode(self.world.fluents()), 0.0, False, True, info

    def _after_step(self, step: WorldStep, info: dict[str, Any]) -> bool:
        stopped = False
        if not step.goal_reached:
            try:
                # Predict the next step from where physics is, as a closed-loop run replans from it.
                self.world.state()
            except StateError as error:
                info["error"] = f"physics is in no symbolic state: {error}"
                stopped = True
            # The verdict includes what reading that state found (a can pushed after the step's check).
            step = self.world.recheck(step)
        record = step.record
        info["mirror"] = {"consistent": record.consistent, "mismatches": [str(m) for m in record.mismatches]}
        info["outcome"] = record.outcome
        return stopped

    def render(self) -> np.ndarray | None:
        """The off-screen MuJoCo frame from the camera of the CLI's video (rgb_array mode)."""
        if self.render_mode != "rgb_array":
            return None
        if self._view is None:
            from tamp_mj.render.view import CAMERA, HEIGHT, WIDTH, SceneView  # OpenGL loads only when rendering

            self._view = SceneView(self.world.scene.model, WIDTH, HEIGHT, CAMERA)
        return self._view.render(self.world.executor.data)

    def close(self) -> None:
        """Frees the view's OpenGL context."""
        if self._view is not None:
            self._view.close()
            self._view = None
