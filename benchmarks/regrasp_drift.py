"""How far a can drifts when an arm puts it down and picks it up again, cycle after cycle.

    MUJOCO_GL=egl python benchmarks/regrasp_drift.py [--arm jaco] [--cycles 8] [--carry true|false]

Instance 0: the arm picks c0 up, carries it off the shelf and back to y = 0.2, then repeats the cycle
put-down, pick-up, retract, extend, move(0, 0.2) (with --carry false: put-down, pick-up only). After
each put-down it prints c0's physical position less its predicted one (RDDL units, x and y), and at
the end the drift per cycle along x and y (the slope of a least-squares line through the errors) and
the largest position error, beside POSITION_TOLERANCE.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from tamp_mj import actions as A  # noqa: E402
from tamp_mj import load_problem  # noqa: E402
from tamp_mj.abstraction import POSITION_TOLERANCE  # noqa: E402
from tamp_mj.executor import Executor  # noqa: E402

APPROACH = (A.move(2, 0), A.extend(), A.move(0, 2), A.pick_up("c0"), A.retract(), A.extend(), A.move(0, 0.2))
CARRY_CYCLE = (A.put_down("c0"), A.pick_up("c0"), A.retract(), A.extend(), A.move(0, 0.2))
STILL_CYCLE = (A.put_down("c0"), A.pick_up("c0"))


def cycle_errors(arm: str, cycles: int, carry: bool) -> tuple[list[tuple[float, float]], float]:
    """c0's (x, y) error in RDDL units after each put-down, over `cycles` regrasp cycles, and the scene's metres per unit."""
    executor = Executor(load_problem(0), arm=arm)
    for action in APPROACH:
        executor.step(action)
    errors = []
    for _ in range(cycles):
        for action in CARRY_CYCLE if carry else STILL_CYCLE:
            record = executor.step(action)
            if "put-down___c0" in action:
                errors.append(tuple(record.physical[f] - record.predicted[f] for f in ("x_position_c(c0)", "y_position_c(c0)")))
    return errors, executor.scene.layout.scale


def main() -> None:
    """Prints the per-cycle errors and the mean drift per cycle."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arm", default="jaco")
    parser.add_argument("--cycles", type=int, default=8)
    parser.add_argument("--carry", choices=("true", "false"), default="true")
    args = parser.parse_args()
    errors, scale = cycle_errors(args.arm, args.cycles, args.carry == "true")
    print("| cycle | x error | y error |\n|---:|---:|---:|")
    for i, (x, y) in enumerate(errors, 1):
        print(f"| {i} | {x:+.4f} | {y:+.4f} |")
    table = np.array(errors)
    drift = np.polyfit(np.arange(len(table)), table, 1)[0] if len(table) > 1 else np.zeros(2)
    print(f"\ndrift per cycle: x {drift[0]:+.4f}, y {drift[1]:+.4f} units ({drift[0] * scale * 1000:+.2f}, "
          f"{drift[1] * scale * 1000:+.2f} mm); largest error {np.abs(table).max():.4f} units; "
          f"POSITION_TOLERANCE {POSITION_TOLERANCE}")


if __name__ == "__main__":
    main()
