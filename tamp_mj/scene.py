"""A MuJoCo scene for any can_storage problem: the rack (models/rack.xml) edited in code, and an arm attached."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import mujoco
import numpy as np

from tamp_mj.arms import DEFAULT_ARM, get_arm
from tamp_mj.arms.base import Arm, Rig
from tamp_mj.arms.limits import check_instance
from tamp_mj.layout import BOARD_THICKNESS, CAN_HEIGHT, POST_SIZE, Layout, can_position
from tamp_mj.problem import Problem

BASE_MODEL = Path(__file__).resolve().parent.parent / "models" / "rack.xml"

HAND_CAMERA = "hand"
"""The camera that rides the arm's lift and looks at its hand: a view into the working shelf."""

CAMERA_SETBACK = 0.2
"""The overview cameras frame the rack from this far (m) in front of the safe position."""


@dataclass(frozen=True)
class Scene:
    """A compiled model of one problem, its arm, and the indices the abstraction and the executor need."""

    problem: Problem
    layout: Layout
    model: mujoco.MjModel
    arm_name: str
    rig: Rig
    can_bodies: Mapping[str, int]
    can_geoms: Mapping[str, int]
    can_dofs: Mapping[str, int]
    welds: Mapping[str, int]
    board_geoms: Mapping[str, int]

    def make_data(self) -> mujoco.MjData:
        """Fresh physics data at the `home` keyframe: the instance's initial state."""
        data = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, data, self.model.key("home").id)
        mujoco.mj_forward(self.model, data)
        return data


def build_spec(problem: Problem, arm: Arm) -> tuple[mujoco.MjSpec, Layout]:
    """The rack's spec, edited for `problem`: boards and cans added, `arm` attached.

    InstanceError if the instance is beyond what the arm can realise (tamp_mj.arms.limits)."""
    check_instance(problem, arm.name)
    layout = arm.make_layout(problem)
    spec = mujoco.MjSpec.from_file(str(BASE_MODEL))
    arm.build(spec, layout)
    _add_shelves(spec, layout, arm)
    _add_cans(spec, layout, arm)
    _aim_cameras(spec, layout)
    body, position = arm.hand_camera(layout)
    spec.body(body).add_camera(name=HAND_CAMERA, pos=position, mode=mujoco.mjtCamLight.mjCAMLIGHT_TARGETBODY,
                               targetbody=arm.hand_body, fovy=60)
    return spec, layout


def build_scene(problem: Problem, arm: str = DEFAULT_ARM) -> Scene:
    """Compiles the scene of `problem` with `arm`, its `home` keyframe set to the instance's initial state."""
    body = get_arm(arm)
    spec, layout = build_spec(problem, body)
    model = spec.compile()
    _set_home(spec, model, body.bind(model, layout), layout)
    model = spec.compile()
    name = lambda kind, n: mujoco.mj_name2id(model, kind, n)  # noqa: E731
    return Scene(
        problem=problem,
        layout=layout,
        model=model,
        arm_name=body.name,
        rig=body.bind(model, layout),
        can_bodies={c: name(mujoco.mjtObj.mjOBJ_BODY, f"can_{c}") for c in problem.cans},
        can_geoms={c: name(mujoco.mjtObj.mjOBJ_GEOM, f"can_{c}") for c in problem.cans},
        can_dofs={c: int(model.jnt_dofadr[name(mujoco.mjtObj.mjOBJ_JOINT, f"can_{c}")]) for c in problem.cans},
        welds={c: name(mujoco.mjtObj.mjOBJ_EQUALITY, f"grasp_{c}") for c in problem.cans},
        board_geoms={s: name(mujoco.mjtObj.mjOBJ_GEOM, f"board_{s}") for s in problem.shelves},
    )


def _add_shelves(spec: mujoco.MjSpec, layout: Layout, arm: Arm) -> None:
    """One board per shelf, bottom-up in instance order, held by corner posts where the arm allows them."""
    frame = spec.worldbody.add_body(name="shelf_frame")
    half_x, half_y = 0.5 * layout.shelf_width, 0.5 * layout.shelf_depth
    for shelf, top in layout.board_tops.items():
        frame.add_geom(
            name=f"board_{shelf}", default=spec.find_default("world"), type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[half_x, half_y, 0.5 * BOARD_THICKNESS], pos=[0, half_y, top - 0.5 * BOARD_THICKNESS],
            material="wood",
        )
    height = layout.top
    rows = (0, 1) if arm.front_posts else (1,)
    setback = arm.post_setback
    for i, (x, y) in enumerate((sx, sy) for sx in (-1, 1) for sy in rows):
        frame.add_geom(
            name=f"post_{i}", default=spec.find_default("world"), type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.5 * POST_SIZE, 0.5 * POST_SIZE, 0.5 * height],
            pos=[x * (half_x + 0.5 * POST_SIZE + setback), y * (layout.shelf_depth + setback) + (0.5 - y) * POST_SIZE, 0.5 * height],
            material="wood",
        )


def _add_cans(spec: mujoco.MjSpec, layout: Layout, arm: Arm) -> None:
    """A cylinder on a free joint per can, standing at its initial place, and its (inactive) grasp weld."""
    initial = layout.problem.initial
    hand = arm.hand_body
    for can in layout.problem.cans:
        body = spec.worldbody.add_body(name=f"can_{can}", pos=can_position(layout, can, initial))
        body.add_freejoint(name=f"can_{can}")
        body.add_geom(
            name=f"can_{can}", default=spec.find_default("can"), type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[layout.can_radii[can], 0.5 * CAN_HEIGHT, 0],
        )
        # Switched on by the executor only while the arm's grip touches the can.
        spec.add_equality(
            name=f"grasp_{can}", type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY,
            name1=hand, name2=f"can_{can}", active=False,
        )


def _aim_cameras(spec: mujoco.MjSpec, layout: Layout) -> None:
    """Points both overview cameras at the middle of the arm and the stack, from far enough to see all of it."""
    front = layout.world_y(layout.problem.safe_y) - CAMERA_SETBACK
    target = np.array([0.0, 0.5 * (front + layout.shelf_depth), 0.45 * layout.top])
    size = max(layout.shelf_width, layout.shelf_depth - front, layout.top)
    views = {
        "front_three_quarter": (np.array([1.0, -0.9, 0.75]), 1.9),
        "into_shelves": (np.array([0.3, -1.0, 0.5]), 2.0),
    }
    for name, (direction, distance) in views.items():
        position = target + distance * size * direction / np.linalg.norm(direction)
        forward = (target - position) / np.linalg.norm(target - position)
        right = np.cross(forward, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        camera = spec.camera(name)
        camera.pos = position
        camera.alt.xyaxes = np.concatenate([right, np.cross(right, forward)])


def _set_home(spec: mujoco.MjSpec, model: mujoco.MjModel, rig: Rig, layout: Layout) -> None:
    """Writes the instance's initial state into the `home` keyframe: the arm's pose, its set-points, the cans."""
    data = mujoco.MjData(model)
    ctrl = rig.home(data, layout.problem.initial)
    for can in layout.problem.cans:
        data.joint(f"can_{can}").qpos = np.concatenate([can_position(layout, can, layout.problem.initial), [1, 0, 0, 0]])
    key = spec.key("home") if any(k.name == "home" for k in spec.keys) else spec.add_key(name="home")
    key.qpos = data.qpos.tolist()
    key.ctrl = ctrl.tolist()
