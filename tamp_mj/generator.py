"""Random, valid can_storage instances from a seed."""

from __future__ import annotations

import argparse
import glob
import math
import os
import secrets
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np

from tamp_mj.errors import InstanceError, TampError, UsageError
from tamp_mj.geometry import Rect, footprint
from tamp_mj.instance_file import EPSILON, SAFE_POSITION_Y, PlacedCan, instance_rddl
from tamp_mj.arms.limits import MIN_CAN_SIDE, SIDE_SLACK
from tamp_mj.problem import load_problem
from tamp_mj.processes import is_running

# Cans are placed at least this far apart (RDDL units) unless a spec asks for
# less. Physics needs no gap (a footprint holds its can and the pads, see
# gantry_layout.PAD_ROOM); the default keeps the generator's output as it always was.
CAN_CLEARANCE = 0.5

# Placements are retried this many times per can before the request is
# declared too crowded for the shelf.
MAX_TRIES = 1000

# Footprints at touching coordinates are computed with rounding errors of a
# few ulps; an overlap smaller than this is touching, as in validation.py.
TOUCH_SLACK = 1e-9

MAX_SHELVES = 100
"""The most shelves the generator writes. pyRDDLGym grounds change-shelf for every ordered pair of
shelves, so loading grows with the square of the count: 100 shelves (10^4 pairs) load in about two
seconds, 10,000 shelves (10^8 pairs) in no time anyone waits for."""

MAX_CANS = 500
"""The most cans the generator writes. Placing a can checks it against every can already on its shelf,
so placement grows with the square of the count; 500 cans on 100 shelves take about six seconds from
the command line on a loaded 2-core machine."""

PROGRESS_SECONDS = 1.0
"""Work that runs longer than this reports its progress on stderr."""


@dataclass(frozen=True)
class GeneratorSpec:
    """What to generate: counts, sizes and placement style, all in RDDL units.

    `shelf_size` is one side (a square shelf) or (x, y). Each side of a can is drawn from `can_size`,
    its depth from `can_depth` if given. `clearance` is the least gap between two cans of a shelf
    (0 lets them touch); `edges` is the chance that a can's x, and independently its y, lies on
    the shelf's edge (both: a corner); `touching` the chance that a can is placed edge to edge
    against a can already on its shelf (it needs `clearance` 0)."""

    n_shelves: int = 2
    n_cans: int = 3
    shelf_size: float | tuple[float, float] = 10.0
    can_size: tuple[float, float] = (1.0, 1.5)
    arm_width: float = 1.0
    horizon: int = 200
    can_depth: tuple[float, float] | None = None
    clearance: float = CAN_CLEARANCE
    edges: float = 0.0
    touching: float = 0.0

    @property
    def shelf_extent(self) -> tuple[float, float]:
        """The shelf's (x, y) extent."""
        if isinstance(self.shelf_size, (tuple, list)):
            return float(self.shelf_size[0]), float(self.shelf_size[1])
        return float(self.shelf_size), float(self.shelf_size)


SPACE: dict[str, GeneratorSpec] = {
    "corners and edges": GeneratorSpec(n_shelves=3, n_cans=4, edges=0.8),
    "touching": GeneratorSpec(n_shelves=2, n_cans=5, clearance=0.0, touching=0.8),
    "touching on edges": GeneratorSpec(n_shelves=3, n_cans=5, clearance=0.0, touching=0.6, edges=0.6),
    "3 x 3, arm 0.5": GeneratorSpec(
        n_shelves=2, n_cans=3, shelf_size=3.0, can_size=(0.5, 1.0), arm_width=0.5, clearance=0.0, touching=0.5, edges=0.5
    ),
    "20 x 5": GeneratorSpec(n_shelves=2, n_cans=4, shelf_size=(20.0, 5.0), edges=0.5),
    "5 x 20": GeneratorSpec(n_shelves=2, n_cans=4, shelf_size=(5.0, 20.0), edges=0.5),
    "arm 0.5": GeneratorSpec(n_shelves=2, n_cans=4, arm_width=0.5, can_size=(0.5, 1.5), clearance=0.0, touching=0.5, edges=0.5),
    "arm 2": GeneratorSpec(n_shelves=2, n_cans=4, arm_width=2.0, can_size=(0.6, 2.5), edges=0.5),
    "deep cans": GeneratorSpec(
        n_shelves=2, n_cans=4, can_size=(0.6, 1.2), can_depth=(1.5, 2.5), clearance=0.0, touching=0.5, edges=0.5
    ),
    "wide cans": GeneratorSpec(n_shelves=2, n_cans=4, can_size=(1.5, 2.5), can_depth=(0.5, 1.0), edges=0.5),
    "6 shelves": GeneratorSpec(n_shelves=6, n_cans=6, edges=0.3),
    "default sizes": GeneratorSpec(n_shelves=4, n_cans=5),
}
"""Named regions of the legal instance space that together cover it: cans on edges, in corners and
touching, shelves of other sizes and shapes, other arm widths, cans of unequal sides, two to six shelves.
The property test (tests/test_legal_space.py) and benchmarks/physics_space.py draw from them."""


def check_spec(seed: int, spec: GeneratorSpec) -> None:
    """Raises InstanceError naming the field and the reason if no instance can be generated from `spec`."""

    def refuse(field: str, reason: str) -> None:
        raise InstanceError("<generated>", field, reason)

    if not isinstance(seed, (int, np.integer)) or seed < 0:
        refuse("seed", f"must be a non-negative integer, got {seed}")
    if spec.n_shelves < 2:
        refuse("n_shelves", f"needs at least two shelves, or the instance starts at its goal, got {spec.n_shelves}")
    if spec.n_cans < 2:
        refuse("n_cans", f"needs at least two cans, or the instance starts at its goal, got {spec.n_cans}")
    if spec.n_shelves > MAX_SHELVES:
        refuse("n_shelves", f"at most {MAX_SHELVES} (loading grows with the square of the shelves), got {spec.n_shelves}")
    if spec.n_cans > MAX_CANS:
        refuse("n_cans", f"at most {MAX_CANS} (placing grows with the square of the cans), got {spec.n_cans}")
    sizes = {"shelf_size": spec.shelf_extent, "can_size": spec.can_size, "arm_width": (spec.arm_width,)}
    if spec.can_depth is not None:
        sizes["can_depth"] = spec.can_depth
    for field, values in sizes.items():
        for value in values:
            if not (math.isfinite(value) and value > 0):
                refuse(field, f"must be positive and finite, got {value}")
    for field in ("can_size", "can_depth"):
        bounds = getattr(spec, field)
        if bounds is not None and bounds[0] > bounds[1]:
            refuse(field, f"MIN ({bounds[0]}) exceeds MAX ({bounds[1]})")
        # Sides are drawn in hundredths, so the thinnest can drawn is MIN rounded; physics refuses thinner (tamp_mj.arms.limits).
        if bounds is not None and round(bounds[0], 2) < MIN_CAN_SIDE - SIDE_SLACK:
            refuse(
                field,
                f"MIN ({bounds[0]:g}) is below {MIN_CAN_SIDE:.2f} units, the thinnest can the physical mirror builds "
                f"(a footprint holds the can and the open pads around it)",
            )
    width, depth = spec.shelf_extent
    if spec.arm_width > width:
        refuse("arm_width", f"{spec.arm_width} is wider than the shelf ({width})")
    deepest = spec.can_size[1] if spec.can_depth is None else spec.can_depth[1]
    depth_field = "can_depth" if spec.can_depth is not None else "can_size"
    if spec.can_size[1] > width or deepest > depth:
        field = "can_size" if spec.can_size[1] > width else depth_field
        refuse(field, f"cans up to {spec.can_size[1]} x {deepest} do not fit on a {width} x {depth} shelf")
    # validation.py: a can held in the safe position must stay clear of the shelves, which start at
    # y = 0; sides are drawn in hundredths, so the deepest can drawn is `deepest` rounded.
    drawn = round(deepest, 2)
    if not SAFE_POSITION_Y + EPSILON + drawn < 0.0:
        shown = f"{deepest:g}" if drawn == deepest else f"{deepest:g}, drawn in hundredths as {drawn:g}"
        refuse(
            depth_field,
            f"cans must be less than {-SAFE_POSITION_Y - EPSILON:g} deep, got up to {shown}: a can held in the safe "
            f"position (SAFE_POSITION_Y = {SAFE_POSITION_Y}, EPSILON = {EPSILON}) would reach onto the shelves",
        )
    if not (math.isfinite(spec.clearance) and spec.clearance >= 0):
        refuse("clearance", f"must be zero or more, got {spec.clearance}")
    for field in ("edges", "touching"):
        if not 0.0 <= getattr(spec, field) <= 1.0:
            refuse(field, f"is a probability in [0, 1], got {getattr(spec, field)}")
    if spec.touching and spec.clearance:
        refuse("touching", f"cans cannot touch while they keep a clearance of {spec.clearance}")
    if spec.horizon < 1:
        refuse("horizon", f"must be at least 1, got {spec.horizon}")


def _reachable_x(spec: GeneratorSpec, size_x: float) -> tuple[float, float]:
    """The range of a can's x from which the arm, inside the shelf, has its centre line over the can."""
    width, half_arm = spec.shelf_extent[0], 0.5 * spec.arm_width
    return max(0.0, half_arm - size_x), min(width - size_x, width - half_arm)


def _leftmost_x(spec: GeneratorSpec, size_x: float) -> float:
    """The least x, in hundredths, from which the arm at the shelf's left wall has its centre line over the can."""
    low_x, _ = _reachable_x(spec, size_x)
    x = round(low_x, 2)
    # Rounding may take the can's right edge a rounding error short of the centre line.
    return x if x + size_x >= 0.5 * spec.arm_width else round(x + 0.01, 2)


def _place(spec: GeneratorSpec, rng: np.random.Generator, size: tuple[float, float], neighbours: list[Rect]) -> tuple[float, float]:
    """A candidate corner for a can of `size`: uniform, then maybe against a neighbour, then maybe on the edges."""
    size_x, size_y = size
    low_x, high_x = _reachable_x(spec, size_x)
    high_y = spec.shelf_extent[1] - size_y
    x = round(float(rng.uniform(low_x, high_x)), 2)
    y = round(float(rng.uniform(0.0, high_y)), 2)
    # Extra draws only when asked for, so the default stream (and output) stays as it was.
    if spec.touching and neighbours and rng.random() < spec.touching:
        other = neighbours[int(rng.integers(len(neighbours)))]
        side = int(rng.integers(4))
        if side < 2:
            x = other.x1 if side == 0 else other.x0 - size_x
            y = round(float(rng.uniform(other.y0 - size_y, other.y1)), 2)
        else:
            y = other.y1 if side == 2 else other.y0 - size_y
            x = round(float(rng.uniform(other.x0 - size_x, other.x1)), 2)
        x, y = round(x, 2), round(y, 2)
    if spec.edges:
        if rng.random() < spec.edges:
            x = _leftmost_x(spec, size_x) if rng.random() < 0.5 else round(high_x, 2)
        if rng.random() < spec.edges:
            y = 0.0 if rng.random() < 0.5 else round(high_y, 2)
    return x, y


class Progress:
    """Reports long work on stderr: a line at most every PROGRESS_SECONDS, none for work that ends sooner."""

    def __init__(self, stream: TextIO | None = None) -> None:
        self.stream = stream
        self.started = self.shown = time.monotonic()

    def __call__(self, message: str) -> None:
        now = time.monotonic()
        if self.stream is not None and now - self.shown >= PROGRESS_SECONDS:
            print(message, file=self.stream, flush=True)
            self.shown = now


def _can_footprints(spec: GeneratorSpec, rng: np.random.Generator, progress: Progress) -> list[tuple[int, Rect]]:
    """A shelf index and a non-overlapping footprint per can; at least two shelves get cans."""
    shelves = rng.integers(0, spec.n_shelves, size=spec.n_cans)
    if len(set(shelves.tolist())) == 1:
        shelves[rng.integers(spec.n_cans)] = (shelves[0] + rng.integers(1, spec.n_shelves)) % spec.n_shelves
    width, depth = spec.shelf_extent
    placed: list[tuple[int, Rect]] = []
    for shelf in shelves.tolist():
        progress(f"placed {len(placed)} of {spec.n_cans} cans ...")
        if spec.can_depth is None:
            size_x, size_y = rng.uniform(*spec.can_size, size=2).round(2)
        else:
            low, high = zip(spec.can_size, spec.can_depth)
            size_x, size_y = rng.uniform(low, high).round(2)
        size_x, size_y = float(size_x), float(size_y)
        neighbours = [r for s, r in placed if s == shelf]
        # Touching cans may overlap by rounding errors; a clearance is kept exactly as it always was.
        gap = spec.clearance if spec.clearance > 0 else -TOUCH_SLACK
        low_x, high_x = _reachable_x(spec, size_x)
        for _ in range(MAX_TRIES):
            x, y = _place(spec, rng, (size_x, size_y), neighbours)
            rect = footprint(x, y, size_x, size_y)
            grown = Rect(x - gap, y - gap, rect.x1 + gap, rect.y1 + gap)
            # Rounding to two decimals may leave the range by less than a hundredth's ulps.
            reachable = low_x - 1e-6 <= x <= high_x + 1e-6
            if reachable and rect.inside(Rect(0.0, 0.0, width, depth)) and not any(grown.overlaps(r) for r in neighbours):
                placed.append((shelf, rect))
                break
        else:
            raise InstanceError("<generated>", "n_cans", f"cannot place {spec.n_cans} cans on {spec.n_shelves} shelves")
    return placed


def instance_text(seed: int, spec: GeneratorSpec, progress: Progress | None = None) -> str:
    """The RDDL text of the random instance for `seed` (reporting long work to `progress`)."""
    check_spec(seed, spec)
    placed = _can_footprints(spec, np.random.default_rng(seed), progress or Progress())
    # A side is drawn in hundredths; x1 - x0 gives it back up to a rounding error.
    cans = [PlacedCan(s, r.x0, r.y0, round(r.x1 - r.x0, 2), round(r.y1 - r.y0, 2)) for s, r in placed]
    return instance_rddl(
        f"gen_{seed}_{spec.n_shelves}s{spec.n_cans}c", cans, spec.n_shelves, spec.shelf_extent, spec.arm_width,
        horizon=spec.horizon,
        comment=f"can_storage instance generated by tamp_mj.generator (seed {seed}): {spec.n_cans} cans on {spec.n_shelves} shelves.",
    )


DRAFT_PATTERN = ".{name}.{pid}-*.rddl"
"""A draft of `name` written by process `pid`, beside the file it becomes."""


def generate_instance(seed: int, path: str | Path, spec: GeneratorSpec = GeneratorSpec(), progress: Progress | None = None) -> Path:
    """Writes the random instance for `seed` to `path`, checks that it loads, and returns the path.

    InstanceError (field `out`) if the file cannot be written. Nothing is written if the spec is
    refused or the instance does not load: it is written beside `path` first and moved there once
    loaded, and the draft is removed whatever happens (one left by a killed process goes with the next run)."""
    path = Path(path)
    progress = progress or Progress()
    text = instance_text(seed, spec, progress)
    if path.is_dir():
        raise InstanceError(path, "out", f"{path} is a directory; give the path of the .rddl file to write")
    _remove_abandoned_drafts(path)
    draft = path.with_name(DRAFT_PATTERN.format(name=path.name, pid=os.getpid()).replace("*", secrets.token_hex(4)))
    written = False
    try:
        try:
            draft.write_text(text)
            written = True
        except OSError as error:
            raise InstanceError(path, "out", f"cannot write {path}: {error.strerror or error}") from error
        progress(f"loading {path.name} to check it ...")
        try:
            load_problem(draft)
        except InstanceError as error:
            raise InstanceError(path, error.field, error.reason) from error
        try:
            os.replace(draft, path)
            written = False
        except OSError as error:
            raise InstanceError(path, "out", f"cannot write {path}: {error.strerror or error}") from error
    finally:
        if written:
            _remove_draft(draft)
    return path


def _remove_draft(draft: Path) -> None:
    """Removes a draft; a failure is said on stderr, not raised, so that it never hides the error that ended the run."""
    try:
        draft.unlink(missing_ok=True)
    except OSError as error:
        print(f"warning: cannot remove the draft {draft}: {error.strerror or error}", file=sys.stderr)


def _remove_abandoned_drafts(path: Path) -> None:
    """Removes the drafts of `path` that processes no longer running left behind."""
    try:
        drafts = list(path.parent.glob(DRAFT_PATTERN.format(name=glob.escape(path.name), pid="*")))
    except OSError:
        return
    for draft in drafts:
        pid = draft.name[len(path.name) + 2:].split("-")[0]
        if pid.isdigit() and not is_running(int(pid)):
            _remove_draft(draft)


    return True


OPTION_OF_FIELD = {"n_shelves": "shelves", "n_cans": "cans"}
"""The command-line option that sets each GeneratorSpec field whose name differs from it."""


class _Parser(argparse.ArgumentParser):
    """argparse that raises UsageError (one line, naming the option) instead of printing usage and exiting."""

    def error(self, message: str) -> None:  # type: ignore[override]
        field, _, reason = message.partition(": ")
        if field.startswith("argument "):
            field = field[len("argument "):].split("/")[-1].lstrip("-").replace("-", "_")
            raise UsageError(field, reason)
        raise UsageError("arguments", message)


def main(argv: list[str] | None = None) -> int:
    """`python -m tamp_mj.generator --seed 3 --shelves 3 --cans 4 --can-size 1 1.5 --out instance.rddl`."""
    parser = _Parser(prog="python -m tamp_mj.generator", description=__doc__)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--shelves", type=int, default=2)
    parser.add_argument("--cans", type=int, default=3)
    parser.add_argument("--shelf-size", type=float, nargs="+", default=[10.0], metavar="SIDE",
                        help="one side (square) or X Y")
    parser.add_argument("--can-size", type=float, nargs=2, default=(1.0, 1.5), metavar=("MIN", "MAX"),
                        help="the range of each side of a can (of its width only with --can-depth)")
    parser.add_argument("--can-depth", type=float, nargs=2, default=None, metavar=("MIN", "MAX"),
                        help="the range of a can's depth (SIZE_Y_c)")
    parser.add_argument("--arm-width", type=float, default=1.0, help="SIZE_X_a")
    parser.add_argument("--clearance", type=float, default=CAN_CLEARANCE,
                        help=f"least gap between two cans of a shelf (default {CAN_CLEARANCE}; 0 lets them touch)")
    parser.add_argument("--edges", type=float, default=0.0, metavar="P",
                        help="chance that a can's x, and its y, lies on the shelf's edge")
    parser.add_argument("--touching", type=float, default=0.0, metavar="P",
                        help="chance that a can stands edge to edge against another (needs --clearance 0)")
    parser.add_argument("--out", type=Path, required=True, help="the .rddl file to write")
    try:
        args = parser.parse_args(argv)
        if len(args.shelf_size) > 2:
            raise UsageError("shelf_size", f"takes one side or X Y, got {len(args.shelf_size)} numbers")
        shelf_size = args.shelf_size[0] if len(args.shelf_size) == 1 else tuple(args.shelf_size)
        spec = GeneratorSpec(
            n_shelves=args.shelves, n_cans=args.cans, shelf_size=shelf_size, can_size=tuple(args.can_size),
            arm_width=args.arm_width, can_depth=tuple(args.can_depth) if args.can_depth else None,
            clearance=args.clearance, edges=args.edges, touching=args.touching,
        )
        print(generate_instance(args.seed, args.out, spec, Progress(sys.stderr)))
    except KeyboardInterrupt:
        print("interrupted; nothing written", file=sys.stderr)
        return 130
    except InstanceError as error:
        print(f"error: {OPTION_OF_FIELD.get(error.field, error.field)}: {error.reason}", file=sys.stderr)
        return 2
    except TampError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


def _terminated(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)  # unwinds, so that the draft is removed


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, _terminated)
    sys.exit(main())
