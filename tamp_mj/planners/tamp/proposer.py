"""The move proposer: sampled moves refined by JaxPlan's relaxed gradient until the exact model accepts them."""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from tamp_mj.planners.tamp.compiled import batch_states, state_row
from tamp_mj.planners.tamp.batched import BATCH
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.sensitivity import Sensitivities
from tamp_mj.planners.tamp.snapping import snap
from tamp_mj.planners.tamp.task import BooleanAction, State

# Samples per request that the cheap stage snaps when none of them works as drawn.
SNAPPED = 8


@dataclass(frozen=True)
class Proposal:
    """A move found for one request, and how: by sampling (iteration 0), by the gradient (iteration > 0), or by snapping.

    `outcome` is the exact state after the macro step and its reward, where the batch that judged the move had them.
    """

    move: np.ndarray
    iteration: int | None
    source: str
    outcome: tuple[State, float] | None = None


@dataclass(frozen=True)
class Judged:
    """Moves judged in one exact batch (`MoveProposer.judged`): request i's cold samples are rows i*k to (i+1)*k, and
    `snapped[i]` holds the rows of its working snapped variants, shortest first."""

    moves: np.ndarray
    works: np.ndarray
    nxt: dict[str, np.ndarray]
    reward: np.ndarray
    snapped: list[np.ndarray]

    def proposal(self, row: int, iteration: int | None, source: str) -> Proposal:
        """The move of `row`, with its outcome."""
        return Proposal(self.moves[row], iteration, source, (state_row(self.nxt, row), float(self.reward[row])))


@dataclass
class ProposerStats:
    """What the proposer did over a search: requests, moves found, at which gradient iteration each first worked, cost.

    A gradient iteration is one Adam step of every row of a BATCH-row refinement batch
    (and includes the first call's XLA compile).
    """

    requests: int = 0
    sampled: int = 0
    refined: int = 0
    screened_out: int = 0
    found: int = 0
    by_sampling: int = 0
    by_gradient: int = 0
    by_snapping: int = 0
    calls: int = 0
    gradient_iterations: int = 0
    gradient_seconds: float = 0.0
    first_iterations: Counter = field(default_factory=Counter)

    def as_dict(self) -> dict:
        """The stats, JSON-ready."""
        return {
            "requests": self.requests, "sampled": self.sampled, "refined": self.refined, "screened_out": self.screened_out, "found": self.found, "by_sampling": self.by_sampling,
            "by_gradient": self.by_gradient, "by_snapping": self.by_snapping, "calls": self.calls,
            "batch": BATCH, "gradient_iterations": self.gradient_iterations,
            "seconds_per_gradient_iteration": self.gradient_seconds / max(self.gradient_iterations, 1),
            "first_iterations": dict(sorted(self.first_iterations.items(), key=lambda kv: (kv[0] == "snap", int(kv[0]) if kv[0] != "snap" else 0))),
        }


class MoveProposer:
    """Finds, per (state, boolean) request, a move after which the boolean changes the exact state."""

    def __init__(self, dynamics: Dynamics, samples: int, iterations: int, sample_range: float, learning_rate: float,
                 final_weight: float, snap_radius: float, move_successors: int, rng: np.random.Generator,
                 screen: bool = True, sampling: str = "targets") -> None:
        self.dynamics = dynamics
        self.task = dynamics.task
        self.samples = samples
        self.iterations = iterations
        self.sample_range = sample_range * self.task.scale
        self.learning_rate = learning_rate * self.task.scale
        self.final_weight = final_weight
        self.snap_radius = snap_radius * self.task.scale
        self.move_successors = move_successors
        self.rng = rng
        self.screen = screen
        self.sampling = sampling
        self.stats = ProposerStats()
        self.sensitivities = Sensitivities(dynamics)
        self._bound = self.task.scale

    def propose(self, requests: list[tuple[State, BooleanAction | None]]) -> list[list[Proposal] | None]:
        """Both stages in turn: sampling (and snapping) first, the gradient for the requests it left unsolved."""
        results: list[list[Proposal] | None] = list(self.sample(requests))
        unsolved = [i for i, found in enumerate(results) if not found]
        for i, found in zip(unsolved, self.refine([requests[i] for i in unsolved])):
            results[i] = found
        return results

    def sample(self, requests: list[tuple[State, BooleanAction | None]], variants: bool = False,
               snap_failed: bool = True, rates_of: list[State] = ()) -> list[list[Proposal]]:
        """The cheap stage, per request: cold samples judged in the exact model, and their snapped variants if none works.

        [] where neither found a move: the request is left for `refine`. For a boolean at
        most two moves (the shortest working sample, and the working one farthest from it), for a move alone up to
        `move_successors` of each kind. With `variants` (booleans that work without a
        move: other places to do them), up to `move_successors` of each kind for a boolean too.
        Without `snap_failed`, a boolean none of whose samples works gets [] unsnapped. The rates at the states of
        `rates_of` are read off the same batch and kept.
        """
        if not requests:
            return []
        k = self.samples
        starts = self.cold_samples(requests)
        # Snapping rides in the samples' batch wherever it may be needed: a program call costs about the same for
        # 64 rows as for 1024, so snapping a request that turns out to need none costs rows, not a call.
        judged = self.judged(requests, starts, [variants or b is None or snap_failed for _, b in requests], rates_of)
        works = judged.works[:len(requests) * k].reshape(len(requests), k)
        if not variants:
            self.stats.requests += len(requests)
            self.stats.sampled += len(requests)
        results: list[list[Proposal]] = []
        for i, (_, boolean) in enumerate(requests):
            ok = i * k + np.flatnonzero(works[i])
            if boolean is not None:
                # The shortest working move first: it disturbs the least of what the plan has not planned yet.
                ok = ok[np.argsort(np.abs(judged.moves[ok]).sum(axis=1), kind="stable")]
            snapped = judged.snapped[i] if boolean is None or variants or not len(ok) else ok[:0]
            if boolean is None or variants:
                count = self.move_successors
                results.append(_distinct([judged.proposal(r, 0, "sampling") for r in ok[:count]]
                                         + [judged.proposal(r, None, "snapping") for r in snapped[:count]]))
                continue
            pool, source, iteration = (ok, "sampling", 0) if len(ok) else (snapped, "snapping", None)
            chosen = [judged.proposal(pool[0], iteration, source)] if len(pool) else []
            if chosen:
                self._count(chosen[0])
            if len(pool) > 1:
                # The farthest too: where the search comes out of a move changes what the plan can do next
                # (how far ahead of the arm a picked-up can sits), which the shortest alone leaves to chance.
                first = judged.moves[pool[0]]
                farthest = max(pool[1:], key=lambda r: float(np.abs(judged.moves[r] - first).sum()))
                chosen.append(judged.proposal(farthest, iteration, source))
            results.append(chosen)
        return results

    def judged(self, requests: list[tuple[State, BooleanAction | None]], starts: list[np.ndarray],
               snapping: list[bool], rates_of: list[State] = ()) -> Judged:
        """Every request's cold samples `starts`, and the snapped variants of the first SNAPPED of them where
        `snapping`, judged in one exact batch; the rates at the states of `rates_of` are read off it and kept."""
        k = self.samples
        states, booleans, has_boolean = self._rows(requests, len(requests) * k)
        moves = np.concatenate(starts)
        snapped_requests = [i for i, snaps in enumerate(snapping) if snaps] if self.snap_radius > 0.0 else []
        variant_of = np.zeros(0, int)
        if snapped_requests:
            per = min(SNAPPED, k)
            asked = [requests[i] for i in snapped_requests]
            snap_states, snap_booleans, snap_has = self._rows(asked, len(asked) * per, per)
            variants = self._snap_variants(asked, snap_states, np.concatenate([starts[i][:per] for i in snapped_requests]), per)
            # Only the variants that reached a landmark are judged: the others are no moves at all.
            rows, columns = np.nonzero(~np.isnan(variants).any(axis=2))
            variant_of = rows // per
            states = {n: np.concatenate([v, snap_states[n][rows]]) for n, v in states.items()}
            booleans = {n: np.concatenate([v, snap_booleans[n][rows]]) for n, v in booleans.items()}
            has_boolean = np.concatenate([has_boolean, snap_has[rows]])
            moves = np.concatenate([moves, variants[rows, columns]])
        works, nxt, reward, _, _ = self.sensitivities.macro(states, moves, booleans, has_boolean, list(rates_of))
        snapped = [np.zeros(0, int) for _ in requests]
        first_variant = len(requests) * k
        for j, i in enumerate(snapped_requests):
            found = first_variant + np.flatnonzero(variant_of == j)
            found = found[works[found]]
            snapped[i] = found[np.argsort(np.abs(moves[found]).sum(axis=1), kind="stable")]
        return Judged(moves, works, nxt, reward, snapped)

    def refine(self, requests: list[tuple[State, BooleanAction | None]],
               deadline: float | None = None) -> list[list[Proposal] | None]:
        """The gradient stage, per request: the moves found, at most one for a boolean, up to
        `move_successors` for a move alone; None for a request screened out.

        A request whose relaxed objective is exactly 0 at every sample is dropped unrefined:
        a condition of its boolean that no move changes is false (a can on another shelf,
        no can held), and the relaxed model, whose boolean fluents are exactly 0 or 1
        here, knows it exactly. Past `deadline` (a perf_counter time) the batches left are
        not run and their requests get [].
        """
        if not requests:
            return []
        self.stats.refined += len(requests)
        if self.iterations == 0:
            return [[] for _ in requests]
        starts = self.cold_samples(requests)
        live = self._screen(requests, starts) if self.screen else list(range(len(requests)))
        self.stats.screened_out += len(requests) - len(live)
        results: list[list[Proposal] | None] = [None for _ in requests]
        per_call = max(1, BATCH // self.samples)
        for begin in range(0, len(live), per_call):
            chosen = live[begin:begin + per_call]
            if deadline is not None and time.perf_counter() > deadline:
                for index in chosen:
                    results[index] = []
                continue
            for index, found in zip(chosen, self._propose([requests[i] for i in chosen], [starts[i] for i in chosen])):
                results[index] = found
        return results

    def cold_samples(self, requests: list[tuple[State, BooleanAction | None]]) -> list[np.ndarray]:
        """The starting moves of every request: `samples` per request, cold (no move known to work).

        'targets': each move component aims a real fluent it moves at a value drawn
        uniformly over the instance's range of real values (the component's rate read off
        the exact model); a component that moves nothing, and every component under 'box',
        is drawn uniformly in +-sample_range.
        """
        if not requests:
            return []
        dims, k = self.dynamics.dims, self.samples
        # One draw of every request's box samples, then one of every request's targets: the stream of a draw per request.
        box = self.rng.uniform(-self.sample_range, self.sample_range, (len(requests), k, dims))
        if self.sampling == "box" or dims == 0:
            return list(box)
        order, base, rates = self._sensitivity(requests)
        low, high = float(self.task.landmarks.min()), float(self.task.landmarks.max())
        targets = self.rng.uniform(low, high, (len(requests), k, dims))
        position = {key: i for i, key in enumerate(order)}
        rows = np.array([position[id(state)] for state, _ in requests])
        # Per request and component, the entry it moves fastest (the first of equals), its rate and its value.
        entry = np.argmax(np.abs(rates[rows]), axis=2)
        rate = np.take_along_axis(rates[rows], entry[:, :, None], axis=2)[:, :, 0]
        value = np.take_along_axis(base[rows], entry, axis=1)
        moving = rate != 0.0
        aimed = (targets - value[:, None, :]) / np.where(moving, rate, 1.0)[:, None, :]
        return list(np.where(moving[:, None, :], aimed, box))

    def _sensitivity(self, requests):
        """The exact model's rates at each distinct state of `requests`: (state ids in order, values, rates)."""
        unique = {id(s): s for s, _ in requests}
        order = list(unique)
        base, rates = self.sensitivities(list(unique.values()))
        return order, base, rates

    def _screen(self, requests, starts) -> list[int]:
        """The requests whose relaxed objective is nonzero at some sample."""
        dyn, k = self.dynamics, self.samples
        states, booleans, has_boolean = self._rows(requests, len(requests) * k)
        values = dyn.objective(states, np.concatenate(starts), booleans, has_boolean).reshape(len(requests), k)
        return [i for i in range(len(requests)) if np.abs(values[i]).max() > 0.0]

    def _rows(self, requests, size: int, per_request: int | None = None):
        """The batch rows of `requests`, `per_request` rows each (`samples` if None), padded to `size`."""
        dyn, task = self.dynamics, self.task
        k = self.samples if per_request is None else per_request
        unique = {id(s): s for s, _ in requests}
        order = {key: i for i, key in enumerate(unique)}
        index = np.repeat([order[id(s)] for s, _ in requests], k)
        index = np.concatenate([index, np.full(size - len(index), index[-1])])
        distinct = batch_states(list(unique.values()), task.state_names, len(unique))
        states = {n: np.take(v, index, axis=0) for n, v in distinct.items()}
        booleans = {n: np.zeros((size,) + task.action_shape(n), bool) for n in dyn.boolean_names}
        has_boolean = np.zeros(size, bool)
        for i, (_, boolean) in enumerate(requests):
            if boolean is not None:
                booleans[boolean.name][(slice(i * k, (i + 1) * k),) + boolean.index] = True
                has_boolean[i * k:(i + 1) * k] = True
        return states, booleans, has_boolean

    def _propose(self, requests: list[tuple[State, BooleanAction | None]], starts: list[np.ndarray]) -> list[list[Proposal]]:
        """One refinement batch: the requests' samples refined, judged at every iterate, snapped, chosen."""
        dyn, k = self.dynamics, self.samples
        rows = len(requests) * k
        size = BATCH
        states, booleans, has_boolean = self._rows(requests, size)
        start = np.concatenate(starts + [np.zeros((size - rows, dyn.dims))])
        started = time.perf_counter()
        moves, objective = dyn.refine(states, booleans, has_boolean, start, self.iterations, self.learning_rate,
                                      -self._bound, self._bound, self.final_weight)
        self.stats.gradient_seconds += time.perf_counter() - started
        self.stats.gradient_iterations += self.iterations
        steps = self.iterations + 1
        repeat = {n: np.repeat(v, steps, axis=0) for n, v in states.items()}
        works = dyn.macro(repeat, moves.reshape(size * steps, -1), {n: np.repeat(v, steps, axis=0) for n, v in booleans.items()},
                          np.repeat(has_boolean, steps))[0].reshape(size, steps)
        snapped, snapped_works = self._snapped(requests, states, booleans, has_boolean, moves[:, -1])
        self.stats.calls += 1
        results = []
        for i, (_, boolean) in enumerate(requests):
            rows_i = slice(i * k, (i + 1) * k)
            found = self._choose(moves[rows_i], objective[rows_i], works[rows_i], snapped[rows_i],
                                 snapped_works[rows_i], alone=boolean is None)
            # A move alone always "works" (it moves): only boolean requests measure the proposer.
            if found and boolean is not None:
                self._count(found[0])
            results.append(found)
        return results

    def _snapped(self, requests, states, booleans, has_boolean, final):
        """Snapped variants of every final move, (rows, variants, dims), and which of them the exact model accepts."""
        dyn = self.dynamics
        size = len(final)
        if self.snap_radius <= 0.0:
            return np.zeros((size, 0, dyn.dims)), np.zeros((size, 0), bool)
        variants = self._snap_variants(requests, states, final, self.samples)
        # Only the variants that reached a landmark are judged: the others are no moves at all.
        rows, columns = np.nonzero(~np.isnan(variants).any(axis=2))
        works = np.zeros(variants.shape[:2], bool)
        if len(rows):
            works[rows, columns] = dyn.macro({n: v[rows] for n, v in states.items()}, variants[rows, columns],
                                             {n: v[rows] for n, v in booleans.items()}, has_boolean[rows])[0]
        return variants, works

    def _snap_variants(self, requests, states, final, k: int) -> np.ndarray:
        """Snapped variants of every final move (`k` rows per request, then padding), (rows, variants, dims); NaN where
        a variant reached no landmark."""
        size = len(final)
        # Requests from one state share its landmarks.
        landmarks_of = {id(s): self._landmarks(s) for s, _ in requests}
        per_request = [np.repeat(landmarks_of[id(s)][None], k, axis=0) for s, _ in requests]
        landmarks = np.concatenate(per_request + [np.repeat(per_request[-1][:1], size - len(requests) * k, axis=0)])
        order, base, rates = self._sensitivity(requests)
        per_row = np.array([order.index(id(s)) for s, _ in requests for _ in range(k)], dtype=int)
        per_row = np.concatenate([per_row, np.full(size - len(per_row), per_row[-1])])
        return snap(self.dynamics, states, final, landmarks, self.snap_radius, rates=(base[per_row], rates[per_row]))

    def _choose(self, moves, objective, works, snapped, snapped_works, alone: bool) -> list[Proposal]:
        """The moves to return for one request.

        For a boolean: the latest working iterate of the sample with the best relaxed
        objective, or, if no iterate works, the best working snapped move. For a move alone
        (no boolean to make apply), the best few of both kinds: the search ranks them.
        """
        per_sample = []
        for sample in range(len(moves)):
            working = np.flatnonzero(works[sample])
            if working.size:
                last = int(working[-1])
                per_sample.append((objective[sample, last], int(working[0]), moves[sample, last]))
        per_sample.sort(key=lambda p: -p[0])
        snaps = sorted(((objective[s, -1], 0, snapped[s, v]) for s, v in zip(*np.nonzero(snapped_works))), key=lambda p: -p[0])
        first = min((p[1] for p in per_sample), default=None)
        found = [Proposal(m, first, "sampling" if first == 0 else "gradient") for _, _, m in per_sample]
        by_snapping = [Proposal(m, None, "snapping") for _, _, m in snaps]
        if alone:
            count = self.move_successors
            return _distinct(found[:count] + by_snapping[:count])
        if found:
            return found[:1]
        return by_snapping[:1]

    def _count(self, proposal: Proposal) -> None:
        self.stats.found += 1
        if proposal.source == "sampling":
            self.stats.by_sampling += 1
        elif proposal.source == "gradient":
            self.stats.by_gradient += 1
        else:
            self.stats.by_snapping += 1
        self.stats.first_iterations[str(proposal.iteration) if proposal.iteration is not None else "snap"] += 1

    def _landmarks(self, state: State) -> np.ndarray:
        """Values a moved fluent may be snapped onto: the instance's real constants and the state's real fluents."""
        ranges = self.task.model.variable_ranges
        reals = [np.ravel(state[n]).astype(float) for n in self.task.state_names if ranges[n] in ("real", "int")]
        return np.concatenate([self.task.landmarks] + reals)


def _distinct(proposals: list[Proposal]) -> list[Proposal]:
    """The proposals whose moves differ, first kept."""
    kept: list[Proposal] = []
    for proposal in proposals:
        if all(np.max(np.abs(proposal.move - other.move), initial=0.0) > 1e-9 for other in kept):
            kept.append(proposal)
    return kept
