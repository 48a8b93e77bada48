"""The task's dynamics as batched JAX programs: exact macro steps and steps, the relaxed objective and its refinement."""

from __future__ import annotations

import functools
import time

import jax
import jax.numpy as jnp
import numpy as np

from tamp_mj.planners.jaxplan.cache import enable_compilation_cache
from tamp_mj.planners.tamp.batched import BatchedProgram
from tamp_mj.planners.tamp.compiled import CompiledModel, exact_model, float64, relaxed_model, shape_signature
from tamp_mj.planners.tamp.stored_program import StoredProgram
from tamp_mj.planners.tamp.task import Task

# Reals closer than this are the same value: the determinized dynamics are exact, so a
# step that does nothing leaves every fluent bit for bit where it was.
SAME = 1e-12


_PROGRAMS_KEPT = 8
_programs: dict[tuple, "Dynamics"] = {}


class Dynamics:
    """Exact and relaxed steps of one task, vectorised over batches of (state, move, boolean) triples.

    The instance's non-fluents and the relaxation's weights are arguments of every
    program, not constants in it: instances of one domain with the same object counts
    share compiled programs through JAX's persistent cache.
    """

    def __init__(self, task: Task, weight: float) -> None:
        enable_compilation_cache()
        with float64():
            self.task = task
            self.exact: CompiledModel = exact_model(task)
            self._relaxed: CompiledModel | None = None
            self.weight = weight
            self.layout = [(name, task.action_shape(name)) for name in task.real_actions]
            self.dims = int(sum(int(np.prod(shape)) for _, shape in self.layout))
            self.boolean_names = tuple(sorted({b.name for b in task.booleans}))
            ranges = task.model.variable_ranges
            # The state fluents a move can change continuously, and the others.
            self.real_states = tuple(n for n in task.state_names if ranges[n] in ("real", "int"))
            self._bool_states = tuple(n for n in task.state_names if ranges[n] not in ("real", "int"))
            self._constants = {"exact": (self.exact.non_fluents, self.exact.params), "scale": np.asarray(task.scale)}
            # Tasks of one shape signature run the programs of the first one built (traced once), with their own constants.
            self._programs = _programs.setdefault((shape_signature(task), weight), self)
            if self._programs is self:
                stored = stored_key(task)
                self._macro = BatchedProgram(StoredProgram("macro", jax.vmap(self._exact_macro, in_axes=(None, 0, 0, 0, 0)), stored))
                self._step = BatchedProgram(StoredProgram("step", jax.vmap(self._exact_step, in_axes=(None, 0, 0, 0)), stored))
                self._values = BatchedProgram(jax.jit(jax.vmap(self._objective, in_axes=(None, 0, 0, 0, 0, None))))
            while len(_programs) > _PROGRAMS_KEPT:
                _programs.pop(next(iter(_programs)))
            self._trace_seconds = self._warm_up() if self._programs is self else 0.0

    def _warm_up(self) -> float:
        """Traces and compiles the exact programs now, so that a search's clock does not run through their compiles."""
        started = time.perf_counter()
        rows = 1
        states = {n: np.asarray(v)[None] for n, v in self.task.initial.items()}
        booleans = {n: np.zeros((rows,) + self.task.action_shape(n), bool) for n in self.boolean_names}
        self.macro(states, np.zeros((rows, self.dims)), booleans, np.zeros(rows, bool))
        self.step(states, np.zeros((rows, self.dims)), booleans)
        return time.perf_counter() - started

    @property
    def relaxed(self) -> CompiledModel:
        """JaxPlan's relaxed step, compiled on first use: a search that sampling serves alone never pays for it."""
        return self.compile_relaxed()

    def compile_relaxed(self) -> CompiledModel:
        """The relaxed step, compiled now if it was not yet."""
        if self._programs is not self:
            self._programs.compile_relaxed()
        if self._relaxed is None:
            with float64():
                self._relaxed = relaxed_model(self.task, self.weight)
            self._constants["relaxed"] = (self._relaxed.non_fluents, self._relaxed.params)
        return self._relaxed

    @property
    def _weighted(self) -> tuple:
        """The relaxed model's sigmoid weights, which the refinement anneals."""
        return tuple(k for k, owner in self.relaxed.overrides.items()
                     if owner == "SigmoidRelational" and k in self.relaxed.params)

    @property
    def compile_seconds(self) -> float:
        """Seconds spent compiling the models and their exact programs so far (the relaxed one only once used)."""
        return self.exact.seconds + self._trace_seconds + (self._relaxed.seconds if self._relaxed is not None else 0.0)

    # ---- moves as flat vectors ------------------------------------------------

    def unflatten(self, flat: np.ndarray) -> dict[str, np.ndarray]:
        """A flat move vector as lifted real action arrays."""
        actions, offset = {}, 0
        for name, shape in self.layout:
            size = int(np.prod(shape))
            actions[name] = np.reshape(np.asarray(flat[offset:offset + size], dtype=float), shape)
            offset += size
        return actions

    def flatten(self, lifted: dict) -> np.ndarray:
        """Lifted real action arrays as a flat move vector."""
        if not self.layout:
            return np.zeros(0)
        return np.concatenate([np.ravel(np.asarray(lifted[name], dtype=float)) for name, _ in self.layout])

    # ---- traced helpers --------------------------------------------------------

    def _moves(self, flat):
        actions, offset = {}, 0
        for name, shape in self.layout:
            size = int(np.prod(shape))
            actions[name] = jnp.reshape(flat[offset:offset + size], shape)
            offset += size
        return actions

    def _action(self, flat, booleans, dtype):
        """The lifted action with moves `flat` and boolean arrays `booleans` (cast to `dtype` if given)."""
        action = dict(self._moves(flat))
        for name in self.boolean_names:
            action[name] = booleans[name] if dtype is None else jnp.asarray(booleans[name], dtype=dtype)
        return action

    def _no_booleans(self, dtype=bool):
        return {n: jnp.zeros(self.task.action_shape(n), dtype) for n in self.boolean_names}

    def _changed(self, a, b):
        flags = [jnp.any(jnp.abs(jnp.asarray(a[n], jnp.float64) - jnp.asarray(b[n], jnp.float64)) > SAME) for n in a]
        return functools.reduce(jnp.logical_or, flags, jnp.array(False))

    def _exact_macro(self, constants, state, flat, booleans, has_boolean):
        """The exact macro step: the move (none if zero), then (if `has_boolean`) the boolean; whether each did something."""
        nf, params = constants["exact"]
        moved_state, moved_reward = self.exact.step(state, self._action(flat, self._no_booleans(), None), nf, params)
        still = jnp.all(flat == 0.0) & has_boolean
        first = {n: jnp.where(still, jnp.asarray(state[n], moved_state[n].dtype), moved_state[n]) for n in moved_state}
        reward1 = jnp.where(still, 0.0, moved_reward)
        second, reward2 = self.exact.step(first, self._action(jnp.zeros_like(flat), booleans, None), nf, params)
        moved = self._changed(first, state)
        acted = self._changed(second, first)
        nxt = {n: jnp.where(has_boolean, second[n], first[n]) for n in first}
        reward = jnp.where(has_boolean, reward2, reward1)
        # A zero move is no part of the macro step; a nonzero one must do something.
        move_ok = moved | jnp.all(flat == 0.0)
        works = jnp.where(has_boolean, move_ok & acted, moved)
        return works, nxt, reward, first, reward1

    def _exact_step(self, constants, state, flat, booleans):
        """One exact step with the moves `flat` and the booleans `booleans` in the same action."""
        nf, params = constants["exact"]
        return self.exact.step(state, self._action(flat, booleans, None), nf, params)

    def _objective(self, constants, flat, state, booleans, has_boolean, params):
        """The relaxed change the boolean makes after the move; without a boolean, the relaxed reward after the move."""
        nf, _ = constants["relaxed"]
        soft = {n: jnp.asarray(v, jnp.float64) for n, v in state.items()}
        first, reward1 = self.relaxed.step(soft, self._action(flat, self._no_booleans(jnp.float64), jnp.float64), nf, params)
        second, _ = self.relaxed.step(first, self._action(jnp.zeros_like(flat), booleans, jnp.float64), nf, params)

        # Squared, so that no change at all is exactly 0 (Adam does not mind the scale of the gradient).
        def size(n):
            return jnp.sum(jnp.square(second[n] - first[n]))

        change = sum(size(n) for n in self._bool_states) + sum(size(n) for n in self.real_states) / constants["scale"] ** 2
        return jnp.where(has_boolean, change, reward1)

    # ---- batched programs ------------------------------------------------------

    def macro(self, states: dict, moves: np.ndarray, booleans: dict, has_boolean: np.ndarray):
        """Exact macro steps of a batch: (works, next states, rewards, states after the move, rewards after the move)."""
        return self._programs._macro(self._constants, (states, moves, booleans, has_boolean))

    def step(self, states: dict, moves: np.ndarray, booleans: dict) -> tuple[dict, np.ndarray]:
        """One exact step per row, moves and booleans in the same action: (next states, rewards)."""
        return self._programs._step(self._constants, (states, moves, booleans))

    def objective(self, states: dict, moves: np.ndarray, booleans: dict, has_boolean: np.ndarray) -> np.ndarray:
        """The relaxed objective of each move: exactly 0 where the relaxed model sees the boolean change nothing."""
        return self._programs._values(self._constants, (moves, states, booleans, has_boolean), (self.relaxed.params,))

    @functools.lru_cache(maxsize=8)
    def _refiner(self, iterations: int):
        def one(constants, state, booleans, has_boolean, start, lr, low, high, schedule):
            grad = jax.value_and_grad(self._objective, argnums=1)
            base = constants["relaxed"][1]

            def body(carry, weight):
                m, mom, vel, t = carry
                params = dict(base)
                for key in self._weighted:
                    params[key] = weight
                value, g = grad(constants, m, state, booleans, has_boolean, params)
                g = jnp.where(jnp.isfinite(g), g, 0.0)
                t = t + 1
                mom = 0.9 * mom + 0.1 * g
                vel = 0.999 * vel + 0.001 * g * g
                step = lr * (mom / (1 - 0.9 ** t)) / (jnp.sqrt(vel / (1 - 0.999 ** t)) + 1e-8)
                return (jnp.clip(m + step, low, high), mom, vel, t), (m, value)

            zeros = jnp.zeros_like(start)
            _, out = jax.lax.scan(body, (start, zeros, zeros, 0.0), schedule)
            return out

        return jax.jit(jax.vmap(one, in_axes=(None, 0, 0, 0, 0, None, None, None, None)))

    def refine(self, states: dict, booleans: dict, has_boolean: np.ndarray, start: np.ndarray, iterations: int,
               lr: float, low: float, high: float, final_weight: float) -> tuple[np.ndarray, np.ndarray]:
        """`iterations` Adam steps on the relaxed objective, the sigmoid weight annealed geometrically to `final_weight`.

        Returns every iterate (batch, iterations + 1, dims), the first being `start`, and its relaxed objective.
        """
        self.compile_relaxed()  # before the refiner's arguments are flattened
        schedule = self.weight * (final_weight / self.weight) ** (np.arange(iterations + 1) / max(iterations, 1))
        with float64():
            moves, value = self._programs._refiner(iterations)(self._constants, states, booleans, has_boolean, start,
                                                    lr, low, high, schedule)
            return np.asarray(moves), np.asarray(value)


def stored_key(task: Task) -> tuple:
    """What the exact programs of `task` depend on beyond their arguments, for files kept across processes and clones.

    The domain by content (not by path), the object counts, and the instance's settings
    that the compiler reads outside the fluents' values.
    """
    _, domain_digest, counts = shape_signature(task)
    model = task.model
    return (domain_digest, counts, int(model.horizon), float(model.discount), str(model.max_allowed_actions))
