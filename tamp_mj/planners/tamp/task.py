"""A planning task read from any RDDL model: its fluents, actions, start state and scale, named by the model only."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from pyRDDLGym.core.compiler.initializer import RDDLValueInitializer
from pyRDDLGym.core.compiler.model import RDDLLiftedModel

from tamp_mj import interrupts
from tamp_mj.actions import Action
from tamp_mj.errors import InstanceError

State = dict[str, np.ndarray]
"""A state: each lifted state fluent's value array, as pyRDDLGym's `sampler.subs` holds it."""


@dataclass(frozen=True)
class BooleanAction:
    """One grounded boolean action: its lifted name and the index of its objects."""

    name: str
    index: tuple[int, ...]
    grounded: str


@dataclass
class Task:
    """An RDDL model with a start state: what the search and JaxPlan need, read from the model alone."""

    model: RDDLLiftedModel
    domain_path: Path
    instance_path: Path
    initial: State
    non_fluents: dict[str, np.ndarray]
    state_names: tuple[str, ...]
    real_actions: tuple[str, ...]
    booleans: tuple[BooleanAction, ...]
    stochastic: bool
    scale: float
    landmarks: np.ndarray
    horizon: int
    _action_shapes: dict[str, tuple[int, ...]] = field(default_factory=dict)

    @classmethod
    def from_model(cls, model: RDDLLiftedModel, domain_path: Path, instance_path: Path) -> "Task":
        """The task of a parsed and grounded model, starting in the instance's initial state."""
        values = RDDLValueInitializer(model).initialize()
        ranges = model.variable_ranges
        state_names = tuple(model.state_fluents)
        actions = tuple(model.action_fluents)
        shapes = {name: np.shape(values[name]) for name in actions}
        real_actions = tuple(a for a in actions if ranges[a] in ("real", "int"))
        booleans = []
        for name in actions:
            if ranges[name] != "bool":
                continue
            for index in np.ndindex(*shapes[name]):
                objects = [model.type_to_objects[t][i] for t, i in zip(model.variable_params[name], index)]
                booleans.append(BooleanAction(name, tuple(index), model.ground_var(name, objects)))
        non_fluents = {name: np.asarray(values[name]) for name in model.non_fluents}
        initial = {name: np.asarray(values[name]) for name in state_names}
        reals = [np.ravel(v).astype(float) for n, v in {**non_fluents, **initial}.items() if ranges[n] in ("real", "int")]
        landmarks = np.unique(np.concatenate(reals)) if reals else np.zeros(1)
        scale = float(max(landmarks.max() - landmarks.min(), 1.0))
        return cls(
            model=model,
            domain_path=Path(domain_path),
            instance_path=Path(instance_path),
            initial=initial,
            non_fluents=non_fluents,
            state_names=state_names,
            real_actions=real_actions,
            booleans=tuple(booleans),
            stochastic=_has_random(model),
            scale=scale,
            landmarks=landmarks,
            horizon=int(model.horizon),
            _action_shapes=shapes,
        )

    @classmethod
    def load(cls, domain: str | Path, instance: str | Path) -> "Task":
        """The task of a domain and an instance file, for models that are not can_storage problems."""
        from pyRDDLGym.core.parser.reader import RDDLReader

        from tamp_mj.rddl_parser import built_parser

        try:
            text = RDDLReader(str(domain), str(instance)).rddltxt
            model = RDDLLiftedModel(built_parser().parse(text))
        except Exception as error:  # pyRDDLGym raises many unrelated types
            interrupts.raise_hidden(error)
            raise InstanceError(instance, "structure", str(error).strip() or type(error).__name__) from error
        return cls.from_model(model, Path(domain), Path(instance))

    @property
    def name(self) -> str:
        """The instance's name."""
        return self.model.instance_name

    def action_shape(self, name: str) -> tuple[int, ...]:
        """The lifted shape of an action fluent."""
        return self._action_shapes[name]

    def noop(self) -> dict[str, np.ndarray]:
        """Every action fluent at its default value, lifted."""
        defaults = self.model.action_fluents
        return {name: np.reshape(np.array(defaults[name]), self._action_shapes[name]) for name in defaults}

    def grounded(self, lifted: Mapping[str, Any]) -> Action:
        """A lifted action as a sparse grounded Action: true booleans and nonzero reals only."""
        action: Action = {}
        ranges = self.model.variable_ranges
        for name, value in self.model.ground_vars_with_values(dict(lifted)).items():
            lifted_name = self.model.parse_grounded(name)[0] if "___" in name else name
            if ranges[lifted_name] == "bool":
                if bool(value):
                    action[name] = True
            elif float(value) != 0.0:
                action[name] = float(value)
        return action

    def lifted(self, action: Mapping[str, Any]) -> dict[str, np.ndarray]:
        """A grounded Action as lifted arrays, every other action fluent at its default."""
        arrays = self.noop()
        for name, value in action.items():
            lifted_name, objects = self.model.parse_grounded(name) if "___" in name else (name, [])
            index = tuple(self.model.object_indices(objects)) if objects else ()
            arrays[lifted_name][index] = value
        return arrays


def _has_random(model: RDDLLiftedModel) -> bool:
    """Whether any CPF of the model samples a random variable."""

    def walk(expr) -> bool:
        if getattr(expr, "etype", (None,))[0] == "randomvar":
            return True
        args = getattr(expr, "args", None)
        return isinstance(args, (list, tuple)) and any(walk(a) for a in args if hasattr(a, "etype"))

    return any(walk(expr) for _, expr in model.cpfs.values())
