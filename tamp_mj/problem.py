"""A can_storage domain and instance, parsed, grounded and validated."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
from pyRDDLGym.core.compiler.initializer import RDDLValueInitializer
from pyRDDLGym.core.compiler.model import RDDLLiftedModel
from pyRDDLGym.core.debug.exception import RDDLParseError
from pyRDDLGym.core.parser.reader import RDDLReader

from tamp_mj import interrupts
from tamp_mj.errors import InstanceError, UsageError
from tamp_mj.geometry import Rect, footprint
from tamp_mj.arms.limits import check_instance
from tamp_mj.rddl_files import INSTANCE_NUMBERS, domain_path, instance_path
from tamp_mj.rddl_parser import built_parser
from tamp_mj.symbolic_state import SymbolicState
from tamp_mj.validation import MAX_HORIZON, state_violations, validate_fluents


@dataclass(frozen=True)
class Problem:
    """Everything static about one instance: its files, objects, geometry and initial state."""

    domain_path: Path
    instance_path: Path
    stochastic: bool
    model: RDDLLiftedModel
    shelves: tuple[str, ...]
    cans: tuple[str, ...]
    bounds: Rect
    arm_width: float
    epsilon: float
    safe_y: float
    can_sizes: Mapping[str, tuple[float, float]]
    horizon: int
    discount: float
    initial: SymbolicState

    @property
    def name(self) -> str:
        """The instance's name, as its file spells it."""
        return self.model.instance_name

    @property
    def safe_limit(self) -> float:
        """The arm's y below which its tip is in the safe position, as every domain file tests it.

        A valid tip stands at SAFE_POSITION_Y or on a shelf (y >= MIN_Y), so any limit between the
        two gives the same answer; the domains take the one halfway, which keeps JaxPlan's relaxed
        test off 1/2 when the tip stands on the front edge. Python that decides the safe position
        symbolically uses this limit too: validation accepts a tip a rounding error in front of MIN_Y,
        and there only the domain's limit gives the domain's answer."""
        return 0.5 * (self.bounds.y0 + self.safe_y)

    def in_safe_position(self, arm_y: float) -> bool:
        """Whether a tip at `arm_y` is in the safe position: the domain's safe-position fluent."""
        return arm_y < self.safe_limit

    def can_rect(self, can: str, state: SymbolicState) -> Rect:
        """The footprint of `can` in `state`."""
        size_x, size_y = self.can_sizes[can]
        return footprint(state.cans[can].x, state.cans[can].y, size_x, size_y)


def _library_message(error: Exception) -> str:
    """pyRDDLGym's message without terminal colours or line numbers of its internal concatenated text."""
    text = re.sub(r"\x1b\[[0-9;]*m", "", str(error)).strip() or type(error).__name__
    return re.sub(r"Syntax error on line \d+:", "syntax error near:", text)


def _field_of(error: Exception, default: str) -> str:
    """The fluent a pyRDDLGym message names in <angle brackets>, else `default`."""
    named = re.search(r"<([^<>]+)>", str(error))
    return named.group(1) if named else default


def _parse(text: str, path: Path) -> object:
    parser = built_parser()
    try:
        return parser.parse(text)
    except Exception as error:  # PLY and pyRDDLGym raise several unrelated types
        interrupts.raise_hidden(error)
        raise InstanceError(path, "syntax", _library_message(error)) from error


_NAME = r"([A-Za-z_][\w-]*)"


def _blocks(kind: str, text: str) -> list[str]:
    """The names of the `kind NAME { ... }` blocks of an RDDL text (comments removed)."""
    return re.findall(rf"(?<![\w-]){kind}\s+{_NAME}\s*\{{", text)


def _read_text(path: Path) -> str:
    """A file's text without its comments; InstanceError naming the file if it cannot be read."""
    try:
        return re.sub(r"//[^\n]*", "", path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as error:
        raise InstanceError(path, "file", str(error)) from error


def _check_domain_file(domain: Path, text: str) -> str:
    """The domain's name; InstanceError naming the domain file if it is not one well-formed domain."""
    names = _blocks("domain", text)
    if len(names) != 1:
        if names:
            reason = f"{len(names)} domain blocks ({', '.join(names)}); a domain file holds one domain"
        elif not text.strip():
            reason = "no 'domain NAME { ... }' block: the file is empty"
        elif _blocks("instance", text):
            reason = "no 'domain NAME { ... }' block, but an instance block: is it an instance file?"
        else:
            reason = "no 'domain NAME { ... }' block"
        raise InstanceError(domain, "domain", reason)
    try:
        _parse(text, domain)
    except InstanceError as error:
        # A domain alone lacks the instance blocks; only a syntax error is its fault.
        if isinstance(error.__cause__, RDDLParseError):
            raise
    try:
        RDDLReader(str(domain))
    except RDDLParseError as error:
        # The same: alone, a domain has no instance or non-fluents block; a missing reward, cpfs or pvariables is its own.
        if not re.search(r"(instance|non-fluents) \{", str(error)):
            raise InstanceError(domain, "structure", _library_message(error)) from error
    return names[0]


def _check_instance_file(instance: Path, text: str, domain_name: str) -> None:
    """InstanceError naming the instance file unless it holds one instance (and at most one non-fluents block) of `domain_name`."""
    for kind in ("instance", "non-fluents"):
        names = _blocks(kind, text)
        if len(names) > 1:
            raise InstanceError(instance, kind, f"{len(names)} {kind} blocks ({', '.join(names)}); an instance file holds one")
    if not _blocks("instance", text):
        hint = ": the file is empty" if not text.strip() else (": is it a domain file?" if _blocks("domain", text) else "")
        raise InstanceError(instance, "instance", f"no 'instance NAME {{ ... }}' block{hint}")
    for named in re.findall(rf"(?<![\w-])domain\s*=\s*{_NAME}\s*;", text):
        if named != domain_name:
            raise InstanceError(instance, "domain", f"not a {domain_name} instance (its domain is {named})")
    # pyRDDLGym reads the file's non-fluents block whatever name the instance gives it.
    blocks = _blocks("non-fluents", text)
    for named in re.findall(rf"(?<![\w-])non-fluents\s*=\s*{_NAME}\s*;", text):
        if named not in blocks:
            found = f"the file's non-fluents block is {blocks[0]}" if blocks else "the file has no non-fluents block"
            raise InstanceError(instance, "non-fluents", f"names {named}, which is not defined ({found})")


def _read_model(domain: Path, instance: Path) -> RDDLLiftedModel:
    """Checks each file alone first, so an error is blamed on the right one, then reads both together."""
    domain_name = _check_domain_file(domain, _read_text(domain))
    _check_instance_file(instance, _read_text(instance), domain_name)
    try:
        text = RDDLReader(str(domain), str(instance)).rddltxt
    except Exception as error:
        interrupts.raise_hidden(error)
        raise InstanceError(instance, "structure", _library_message(error)) from error
    ast = _parse(text, instance)
    try:
        return RDDLLiftedModel(ast)
    except Exception as error:
        interrupts.raise_hidden(error)
        raise InstanceError(instance, _field_of(error, "objects"), _library_message(error)) from error


def _named(value: object, field: str) -> str | Path:
    """An instance or domain argument as the text or path that names it; UsageError for any other type."""
    if isinstance(value, (str, Path)):
        return value
    if field == "instance" and isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        if value < 0:  # text would make it a file name
            raise InstanceError(str(value), field, f"unknown instance number; the paper's instances are {INSTANCE_NUMBERS}")
        return str(int(value))
    wanted = "an instance number or a path" if field == "instance" else "a domain name or a path"
    raise UsageError(field, f"must be {wanted}, got {value!r} ({type(value).__name__})")


def load_problem(instance: int | str | Path, domain: str | Path = "deterministic", arm: str | None = None) -> Problem:
    """Loads and validates an instance (0 to 3 or a path) of a domain (a name of rddl_files.DOMAINS or a path);
    with `arm` (tamp_mj.arms.ARMS), also that arm's limits (tamp_mj.arms.limits)."""
    dom, inst = domain_path(_named(domain, "domain")), instance_path(_named(instance, "instance"))
    model = _read_model(dom, inst)
    if model.domain_name != "can_storage":
        raise InstanceError(dom, "domain", f"not a can_storage domain (it defines {model.domain_name})")
    if not 1 <= model.horizon <= MAX_HORIZON:
        raise InstanceError(inst, "horizon", f"must be from 1 to {MAX_HORIZON} steps, got {model.horizon}")
    if not 0.0 <= model.discount <= 1.0:
        raise InstanceError(inst, "discount", f"must be within [0, 1], got {model.discount}")
    try:
        values = RDDLValueInitializer(model).initialize()
    except Exception as error:
        interrupts.raise_hidden(error)
        raise InstanceError(inst, _field_of(error, "init-state"), _library_message(error)) from error
    shelves = tuple(model.type_to_objects.get("shelf", ()))
    cans = tuple(model.type_to_objects.get("can", ()))
    if len(shelves) < 1:
        raise InstanceError(inst, "objects", "an instance needs at least one shelf")
    validate_fluents(inst, shelves, cans, values)
    sizes_x, sizes_y = np.atleast_1d(values["SIZE_X_c"]), np.atleast_1d(values["SIZE_Y_c"])
    problem = Problem(
        domain_path=dom,
        instance_path=inst,
        stochastic="PICK_UP_DECAY" in values,
        model=model,
        shelves=shelves,
        cans=cans,
        bounds=Rect(float(values["MIN_X"]), float(values["MIN_Y"]), float(values["MAX_X"]), float(values["MAX_Y"])),
        arm_width=float(values["SIZE_X_a"]),
        epsilon=float(values["EPSILON"]),
        safe_y=float(values["SAFE_POSITION_Y"]),
        can_sizes={c: (float(sizes_x[i]), float(sizes_y[i])) for i, c in enumerate(cans)},
        horizon=int(model.horizon),
        discount=float(model.discount),
        initial=SymbolicState.from_fluents(values, shelves, cans),
    )
    violation = next(state_violations(problem, problem.initial), None)
    if violation is not None:
        raise InstanceError(inst, *violation)
    if arm is not None:
        check_instance(problem, arm)
    return problem
