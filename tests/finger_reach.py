"""Where the Jaco's fingers reach at a can's height, measured on their collision meshes in a scene."""

from __future__ import annotations

import numpy as np

from tamp_mj import actions as A
from tamp_mj import load_problem
from tamp_mj.arms.jaco import ARM_JOINTS, GRIP_CLOSED, SQUEEZE
from tamp_mj.arms.jaco_layout import GRASP_HEIGHT, rail_offset
from tamp_mj.arms.jaco_motion import FINGER_SLACK
from tamp_mj.arms.limits import JACO_CLEARANCE
from tamp_mj.executor import Executor
from tamp_mj.layout import CAN_HEIGHT, can_position


def finger_reach(radii) -> dict[float, dict[str, list[tuple[float, float, float, float]]]]:
    """For each can radius (m): per grip ('around', 'closed'), each finger's (x0, x1, y0, y1) about the can's
    axis (m), the bounding box of its meshes' vertices below a height of JACO_CLEARANCE over the can's top."""
    problem = load_problem(0)
    executor = Executor(problem, arm="jaco")
    for action in (A.move(2, 0), A.extend(), A.move(0, 2)):
        executor.step(action)
    rig, checker = executor.rig, executor.rig.clearance
    model, data = checker.model, checker.data
    joints = executor.ctrl[[rig.act[j] for j in ARM_JOINTS]]
    lift = float(executor.ctrl[rig.act["lift"]])
    board = executor.scene.layout.board_tops["s1"]
    centre = can_position(executor.scene.layout, "c0", executor.read_state())
    target = np.array([centre[0], centre[1], board + GRASP_HEIGHT])
    rail = float(target[0] + rail_offset(executor.scene.layout, float(target[1])))
    joints = rig.ik.solve(target, rail, lift, joints)
    geom, address = checker.can_geom["c0"], checker.can_qpos["c0"]
    result = {}
    for radius in radii:
        model.geom_size[geom][0] = radius
        model.geom_rbound[geom] = np.hypot(radius, model.geom_size[geom][1])
        checker._place(rail, lift, joints)
        axis = data.site_xpos[rig.pinch] - [0.0, 0.0, GRASP_HEIGHT - 0.5 * CAN_HEIGHT]
        data.qpos[address : address + 7] = [*axis, 1, 0, 0, 0]
        around = np.array([checker._angle(k, "c0", FINGER_SLACK) for k in range(3)])
        closed = np.minimum(np.array([checker._angle(k, "c0", 0.0) for k in range(3)]) + SQUEEZE, GRIP_CLOSED)
        result[radius] = {}
        for name, grip in (("around", around), ("closed", closed)):
            checker._place(rail, lift, joints, grip)
            boxes = []
            for geoms in rig.finger_geoms:
                points = []
                for g in geoms:
                    mesh = model.geom_dataid[g]
                    start = model.mesh_vertadr[mesh]
                    vertices = model.mesh_vert[start : start + model.mesh_vertnum[mesh]]
                    points.append(data.geom_xpos[g] + vertices @ data.geom_xmat[g].reshape(3, 3).T)
                points = np.vstack(points)
                low = points[points[:, 2] < board + CAN_HEIGHT + JACO_CLEARANCE][:, :2] - axis[:2]
                boxes.append((float(low[:, 0].min()), float(low[:, 0].max()), float(low[:, 1].min()), float(low[:, 1].max())))
            result[radius][name] = boxes
    return result
