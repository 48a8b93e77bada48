"""A can_storage domain and instance, parsed, grounded and validated."""

from __future__ import annotations

import contextlib
import io
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
from pyRDDLGym.core.compiler.initializer import RDDLValueInitializer
from pyRDDLGym.core.compiler.model import RDDLLiftedModel
from pyRDDLGym.core.debug.exception import RDDLParseError
from pyRDDLGym.core.parser.parser import RDDLParser
from pyRDDLGym.core.parser.reader import RDDLReader

from tamp_mj.errors import InstanceError
from tamp_mj.geometry import Rect, footprint
from tamp_mj.rddl_files import domain_path, instance_path
from tamp_mj.symbolic_state import SymbolicState
from tamp_mj.validation import validate_fluents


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
    parser = RDDLParser(lexer=None, verbose=False)
    # PLY prints its table warnings on import and build; they are noise for users.
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        parser.build()
    try:
        return parser.parse(text)
    except Exception as error:  # PLY and pyRDDLGym raise several unrelated types
        raise InstanceError(path, "syntax", _library_message(error)) from error


def _read_model(domain: Path, instance: Path) -> RDDLLiftedModel:
    """Parses the domain alone first, so a syntax error is blamed on the right file."""
    try:
        domain_text = domain.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InstanceError(domain, "file", str(error)) from error
    try:
        _parse(re.sub(r"//.*", "", domain_text), domain)
    except InstanceError as error:
        # A domain alone lacks the instance blocks; only a syntax error is its fault.
        if isinstance(error.__cause__, RDDLParseError):
            raise
    try:
        text = RDDLReader(str(domain), str(instance)).rddltxt
    except Exception as error:
        raise InstanceError(instance, "structure", _library_message(error)) from error
    ast = _parse(text, instance)
    try:
        return RDDLLiftedModel(ast)
    except Exception as error:
        raise InstanceError(instance, _field_of(error, "objects"), _library_message(error)) from error


def load_problem(instance: int | str | Path, domain: str | Path = "deterministic") -> Problem:
    """Loads and validates an instance (0 to 3 or a path) of a domain ('deterministic', 'stochastic' or a path)."""
    dom, inst = domain_path(domain), instance_path(instance)
    model = _read_model(dom, inst)
    if model.domain_name != "can_storage":
        raise InstanceError(inst, "domain", f"expected a can_storage instance, got domain {model.domain_name}")
    try:
        values = RDDLValueInitializer(model).initialize()
    except Exception as error:
        raise InstanceError(inst, _field_of(error, "init-state"), _library_message(error)) from error
    shelves = tuple(model.type_to_objects.get("shelf", ()))
    cans = tuple(model.type_to_objects.get("can", ()))
    if len(shelves) < 1:
        raise InstanceError(inst, "objects", "an instance needs at least one shelf")
    validate_fluents(inst, shelves, cans, values)
    sizes_x, sizes_y = np.atleast_1d(values["SIZE_X_c"]), np.atleast_1d(values["SIZE_Y_c"])
    return Problem(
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
