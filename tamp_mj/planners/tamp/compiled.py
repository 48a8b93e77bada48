"""A task's RDDL model compiled by pyRDDLGym-jax, 64-bit: one step of the exact (determinized) or relaxed dynamics."""

from __future__ import annotations

import contextlib
import hashlib
import time
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

import jax
import numpy as np
from pyRDDLGym_jax.core.compiler import JaxRDDLCompiler

from tamp_mj.planners.jaxplan.cache import enable_compilation_cache
# The logic module alone: pyRDDLGym-jax's planner module (seconds to import) is needed only by the whole-plan stage.
from pyRDDLGym_jax.core import logic
from tamp_mj.planners.tamp.determinize import MostLikelyOutcome
from tamp_mj.planners.tamp.task import Task


class ExactMostLikely(MostLikelyOutcome, JaxRDDLCompiler):
    """pyRDDLGym-jax's exact compiler on the determinized model."""


class RelaxedMostLikely(MostLikelyOutcome, logic.DefaultJaxRDDLCompilerWithGrad):
    """JaxPlan's relaxed compiler on the determinized model; a Bernoulli becomes its probability."""

    soft_bernoulli = True


@contextlib.contextmanager
def float64() -> Iterator[None]:
    """JAX in 64-bit for the duration, so the exact model agrees with pyRDDLGym's float64 simulator at boundaries."""
    previous = bool(jax.config.jax_enable_x64)
    jax.config.update("jax_enable_x64", True)
    try:
        yield
    finally:
        jax.config.update("jax_enable_x64", previous)


Step = Callable[[dict, dict, dict, dict], tuple[dict, Any]]
"""step(state, action, non_fluents, params) -> (next state, reward), for one unbatched state."""


@dataclass
class CompiledModel:
    """One compiled step of a model: exact or relaxed, with the arguments it needs."""

    task: Task
    step: Step
    non_fluents: dict[str, np.ndarray]
    params: dict[Any, Any]
    overrides: dict[Any, str]
    seconds: float


def shape_signature(task: Task) -> tuple:
    """What a compiled step depends on beyond its arguments: the domain file and the number of objects of each type.

    The instance's values (non-fluents, start state) are arguments, so tasks with one
    signature share one traced step and the programs built on it.
    """
    counts = tuple(sorted((kind, len(objects)) for kind, objects in task.model.type_to_objects.items()))
    return (str(task.domain_path), _digest(task.domain_path), counts)


_STEPS_KEPT = 8
_steps: OrderedDict[tuple, CompiledModel] = OrderedDict()


def _compile(task: Task, compiler_type: type, **kwargs: Any) -> CompiledModel:
    started = time.perf_counter()
    key = (compiler_type.__name__, shape_signature(task), tuple(sorted(kwargs.items())))
    if key in _steps:
        _steps.move_to_end(key)
        donor = _steps[key]
        non_fluents = {name: np.asarray(task.non_fluents[name]) for name in donor.non_fluents}
        return CompiledModel(task, donor.step, non_fluents, donor.params, donor.overrides, time.perf_counter() - started)
    model = _compile_new(task, compiler_type, started, **kwargs)
    _steps[key] = model
    while len(_steps) > _STEPS_KEPT:
        _steps.popitem(last=False)
    return model


def _compile_new(task: Task, compiler_type: type, started: float, **kwargs: Any) -> CompiledModel:
    compiler = compiler_type(task.model, use64bit=True, **kwargs)
    compiler.compile()
    transition = compiler.compile_transition()
    fls, nfls = compiler.split_fluent_nonfluent(compiler.init_values)
    # Interm and next-state fluents are recomputed every step; their start values only give the shapes.
    # NumPy, not JAX, arrays for the constants and arguments: each eager jnp.asarray or PRNGKey is
    # a small XLA program of its own, lowered in every process (a second or more, cold, on 2 cores).
    template = {name: np.asarray(value) for name, value in fls.items()}
    state_names = task.state_names

    def step(state, action, non_fluents, params):
        key = jax.random.PRNGKey(0)
        fluents = dict(template)
        fluents.update(state)
        fluents.update(action)
        out, log, _ = transition(key, action, fluents, non_fluents, params)
        return {name: out[name] for name in state_names}, log["reward"]

    non_fluents = {name: np.asarray(value) for name, value in nfls.items()}
    params = dict(compiler.model_aux["params"])
    # Jitted on its own, the step is traced once per argument signature and reused by every
    # program that calls it: tracing pyRDDLGym-jax's expression tree is the slow part.
    step = jax.jit(step)
    overrides = dict(compiler.model_aux["overriden"])
    return CompiledModel(task, step, non_fluents, params, overrides, time.perf_counter() - started)


def exact_model(task: Task) -> CompiledModel:
    """The exact step; for a stochastic model, of its most likely outcome."""
    return _compile(task, ExactMostLikely)


def relaxed_model(task: Task, weight: float) -> CompiledModel:
    """JaxPlan's relaxed step (sigmoid weight `weight`, product t-norm, straight-through estimators off)."""
    return _compile(
        task, RelaxedMostLikely, sigmoid_weight=weight, use_sigmoid_ste=False, use_tanh_ste=False,
        use_if_else_ste=False, use_logic_ste=False, print_warnings=False,
    )


_CACHE_SIZE = 8
_cache: OrderedDict[tuple, Any] = OrderedDict()


def cached(key: tuple, build: Callable[[], Any]) -> Any:
    """The value built for `key` in this process, built once: replanning reuses compiled functions."""
    if key in _cache:
        _cache.move_to_end(key)
        return _cache[key]
    enable_compilation_cache()
    value = build()
    _cache[key] = value
    while len(_cache) > _CACHE_SIZE:
        _cache.popitem(last=False)
    return value


def is_cached(key: tuple) -> bool:
    """Whether this process has already built the value for `key`."""
    return key in _cache


def task_key(task: Task) -> tuple:
    """What a compiled function of `task` depends on: its files, named and by content."""
    return files_key(task.domain_path, task.instance_path)


def files_key(domain: Path, instance: Path) -> tuple:
    """A domain and an instance file by path and content: a file rewritten in place is a new task."""
    return (str(domain), str(instance), _digest(domain), _digest(instance))


def _digest(path: Path) -> str | None:
    try:
        return hashlib.sha1(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def batch_states(states: list[dict[str, np.ndarray]], names: tuple[str, ...], size: int) -> dict[str, np.ndarray]:
    """`states` stacked along a new first axis and padded to `size` by repeating the last one."""
    padded = list(states) + [states[-1]] * (size - len(states))
    # np.array of equal-shaped arrays stacks them as np.stack does, in a third of the time.
    return {name: np.array([s[name] for s in padded]) for name in names}


def state_row(batch: dict[str, np.ndarray], index: int) -> dict[str, np.ndarray]:
    """Row `index` of a batch of states, as one state (the inverse of batch_states)."""
    return {name: np.array(value[index]) for name, value in batch.items()}


def bucket(count: int, minimum: int = 16) -> int:
    """The smallest power of two >= `count` (at least `minimum`): few distinct batch shapes, few compiles."""
    size = minimum
    while size < count:
        size *= 2
    return size
