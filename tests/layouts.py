"""Instance files written from a compact layout, for tests that need a particular arrangement of cans."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

Can = tuple[int, float, float, float, float]
"""A can as (shelf index, x, y, SIZE_X_c, SIZE_Y_c)."""


def write_instance(
    path: Path,
    cans: Sequence[Can],
    shelves: int = 2,
    size: tuple[float, float] = (10.0, 10.0),
    arm: float = 1.0,
    epsilon: float = 1.0,
    safe: float = -5.0,
) -> Path:
    """Writes a can_storage instance with these cans, the arm free in the safe position at x = 0 before s1."""
    names = [f"s{i + 1}" for i in range(shelves)]
    cans_ = [f"c{i}" for i in range(len(cans))]
    sizes = "\n".join(f"        SIZE_X_c({c}) = {w}; SIZE_Y_c({c}) = {d};" for c, (_, _, _, w, d) in zip(cans_, cans))
    places = "\n".join(
        f"        on-shelf({c}, {names[s]}) = true; x_position_c({c}) = {x}; y_position_c({c}) = {y};"
        for c, (s, x, y, _, _) in zip(cans_, cans)
    )
    path.write_text(f"""non-fluents layout_nf {{
    domain = can_storage;
    objects {{ shelf : {{{", ".join(names)}}}; can : {{{", ".join(cans_)}}}; }};
    non-fluents {{
        MIN_X = 0.0; MAX_X = {size[0]}; MIN_Y = 0.0; MAX_Y = {size[1]};
        SIZE_X_a = {arm}; EPSILON = {epsilon}; SAFE_POSITION_Y = {safe};
{sizes}
    }};
}}

instance layout {{
    domain = can_storage;
    non-fluents = layout_nf;
    init-state {{
        working-shelf(s1) = true;
        x_position_a = 0.0; y_position_a = {safe};
{places}
    }};
    max-nondef-actions = pos-inf;
    horizon = 200;
    discount = 0.99;
}}
""")
    return path
