"""Inverse kinematics of the Jaco's pinch site: damped least squares on the six arm joints, within their limits."""

from __future__ import annotations

import time

import mujoco
import numpy as np

HAND_DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
"""The pinch site's orientation: its z axis (the approach) straight down, its x axis (the fingers'
closing direction) along the world's x."""

TOLERANCE_POSITION = 1e-4
"""Metres: an IK solution puts the pinch site this close to its target, or it fails."""

TOLERANCE_ANGLE = 1e-3
"""Radians of orientation error an IK solution may leave."""

DAMPING = 1e-4
ITERATIONS = 60

CACHE_ROUNDING = 5
"""Targets are cached by their coordinates rounded to 10 µm."""


class PoseIK:
    """Solves the six arm joints for a pinch-site position with the hand down, the rail and lift given.

    Seeded from the previous solution, so that consecutive waypoints stay on one branch. Solutions are
    cached per (rail, lift, target): a primitive that repeats a motion solves it once."""

    def __init__(self, model: mujoco.MjModel, site: int, qpos: np.ndarray, dofs: list[int]) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self.site = site
        self.qpos = np.asarray(qpos)
        self.dofs = np.asarray(dofs)
        joints = [int(np.flatnonzero(model.jnt_qposadr == q)[0]) for q in self.qpos]
        limited = model.jnt_limited[joints].astype(bool)
        self.low = np.where(limited, model.jnt_range[joints, 0], -np.inf)
        self.high = np.where(limited, model.jnt_range[joints, 1], np.inf)
        self._rail = int(model.jnt_qposadr[model.joint("jaco/rail").id])
        self._lift = int(model.jnt_qposadr[model.joint("jaco/lift").id])
        self.cache: dict[tuple, np.ndarray | None] = {}
        self.solves = 0
        self.iterations = 0
        self.seconds = 0.0
        """Solves run (cache misses), their iterations and wall seconds: the benchmark's IK cost."""

    def solve(self, target: np.ndarray, rail: float, lift: float, seed: np.ndarray) -> np.ndarray | None:
        """The joints that put the pinch site at `target`, hand down; None if none is found within the limits."""
        key = (round(rail, CACHE_ROUNDING), round(lift, CACHE_ROUNDING), *np.round(target, CACHE_ROUNDING))
        if key in self.cache:
            cached = self.cache[key]
            return None if cached is None else cached.copy()
        started = time.perf_counter()
        solved = self._solve(np.asarray(target, float), rail, lift, np.asarray(seed, float))
        self.seconds += time.perf_counter() - started
        self.cache[key] = solved
        return None if solved is None else solved.copy()

    def _solve(self, target: np.ndarray, rail: float, lift: float, seed: np.ndarray) -> np.ndarray | None:
        model, data = self.model, self.data
        data.qpos[self._rail], data.qpos[self._lift] = rail, lift
        q = np.clip(seed, self.low, self.high)
        jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        self.solves += 1
        for _ in range(ITERATIONS):
            self.iterations += 1
            data.qpos[self.qpos] = q
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            rotation = data.site_xmat[self.site].reshape(3, 3)
            position_error = target - data.site_xpos[self.site]
            angle_error = 0.5 * sum(np.cross(rotation[:, i], HAND_DOWN[:, i]) for i in range(3))
            if np.linalg.norm(position_error) < TOLERANCE_POSITION and np.linalg.norm(angle_error) < TOLERANCE_ANGLE:
                return q
            mujoco.mj_jacSite(model, data, jacp, jacr, self.site)
            jacobian = np.vstack([jacp, jacr])[:, self.dofs]
            error = np.concatenate([position_error, angle_error])
            step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + DAMPING * np.eye(6), error)
            q = np.clip(q + step, self.low, self.high)
        return None
