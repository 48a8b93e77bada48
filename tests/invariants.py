"""The domain's invariants, checked on pyRDDLGym's raw fluent arrays."""

from __future__ import annotations

import numpy as np

from tamp_mj.geometry import footprint

TOL = 1e-9


def broken_invariants(fluents, problem) -> list[str]:
    """Every invariant that `fluents` break, in words; empty when all hold."""
    broken = []
    b = problem.bounds
    working = np.asarray(fluents["working-shelf"])
    if working.sum() != 1:
        broken.append(f"{int(working.sum())} working shelves")
    holding = np.asarray(fluents["holding"])
    if holding.sum() > 1:
        broken.append("several cans held")
    x, y = float(fluents["x_position_a"]), float(fluents["y_position_a"])
    if not (b.x0 - TOL <= x and x + problem.arm_width <= b.x1 + TOL):
        broken.append(f"arm x {x} out of bounds")
    if not (abs(y - problem.safe_y) < TOL or b.y0 - TOL <= y <= b.y1 + TOL):
        broken.append(f"arm y {y} neither safe nor on a shelf")
    on_shelf = np.asarray(fluents["on-shelf"])
    rects = {}
    for i, can in enumerate(problem.cans):
        places = np.flatnonzero(on_shelf[i])
        if holding[i] and len(places):
            broken.append(f"held {can} is on a shelf")
        if not holding[i] and len(places) != 1:
            broken.append(f"{can} on {len(places)} shelves")
        w, d = problem.can_sizes[can]
        rect = footprint(float(fluents["x_position_c"][i]), float(fluents["y_position_c"][i]), w, d)
        if not holding[i] and not rect.inside(b):
            broken.append(f"{can} outside its shelf")
        if holding[i] and not (b.x0 - TOL <= rect.x0 and rect.x1 <= b.x1 + TOL):
            broken.append(f"held {can} outside the shelves in x")
        if len(places) == 1:
            rects[can] = (int(places[0]), rect)
    ws = int(np.argmax(working))
    if y >= b.y0:
        bodies = {"the arm": footprint(x, b.y0, problem.arm_width, y - b.y0)}
        for i, can in enumerate(problem.cans):
            if holding[i]:
                w, d = problem.can_sizes[can]
                bodies[f"held {can}"] = footprint(float(fluents["x_position_c"][i]), float(fluents["y_position_c"][i]), w, d)
        for name, body in bodies.items():
            inner = footprint(body.x0 + TOL, body.y0 + TOL, body.x1 - body.x0 - 2 * TOL, body.y1 - body.y0 - 2 * TOL)
            for can, (shelf, rect) in rects.items():
                if shelf == ws and inner.overlaps(rect):
                    broken.append(f"{name} overlaps {can}")
    cans = list(rects)
    for i, a in enumerate(cans):
        for c in cans[i + 1 :]:
            (sa, ra), (sc, rc) = rects[a], rects[c]
            shrunk = footprint(ra.x0 + TOL, ra.y0 + TOL, ra.x1 - ra.x0 - 2 * TOL, ra.y1 - ra.y0 - 2 * TOL)
            if sa == sc and shrunk.overlaps(rc):
                broken.append(f"{a} overlaps {c}")
    return broken
