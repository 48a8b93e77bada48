"""Greedy best-first search over exact states, where a successor is a macro step: an optional move, then one boolean action."""

from __future__ import annotations

import heapq
import itertools
import sys
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from tamp_mj.errors import PlanningError
from tamp_mj.planners.tamp.compiled import batch_states, state_row
from tamp_mj.planners.tamp.dynamics import Dynamics
from tamp_mj.planners.tamp.frozen import frozen_entries, real_entries
from tamp_mj.planners.tamp.options import TampOptions
from tamp_mj.planners.tamp.plan import Step, state_key
from tamp_mj.planners.tamp.proposer import MoveProposer
from tamp_mj.planners.tamp.task import BooleanAction, State, Task

Heuristic = Callable[[dict], np.ndarray]

# The stages of successor generation, cheapest first.
EXPAND, VARY, SAMPLE, GRADIENT = "expand", "vary", "sample", "gradient"

# Why an attempt ended.
GOAL, TIME, BUDGET, STALLED, EMPTY = "goal", "time", "budget", "stalled", "empty"

# A spread move must land a frozen fluent at least this far (RDDL units) from where the boolean alone leaves it.
SPREAD_GAP = 1e-6


@dataclass
class Node:
    """A state reached by the search, how far from the start (steps), how it got there, and what is left to try from it.

    `pending` holds the requests (a boolean, or None for a move alone) that the cheap
    stage found no move for; `attempts` counts the fresh samplings spent on them and
    `refined` whether JaxPlan's gradient has had its turn. `working` holds the booleans
    that work without a move, `working_after` the state each leads to, and `varied`
    whether moves before them have been tried.
    `displacement` is how far the spread move that made it landed the fluents its boolean
    freezes (0 for any other child): spreading attempts expand the farthest first.
    """

    state: State
    g: int
    h: float
    parent: "Node | None"
    steps: tuple[Step, ...]
    pending: list[BooleanAction | None] = field(default_factory=list)
    working: list[BooleanAction] = field(default_factory=list)
    working_after: list[State] = field(default_factory=list)
    varied: bool = False
    attempts: int = 0
    refined: bool = False
    displacement: float = 0.0


class Attempt:
    """One GBFS from the start: spreading or plain, its ties broken deterministically or at random, committed to one
    alternative of the goal or not.

    A spreading attempt also generates, beside each boolean that works without a move, a
    few moves before it (`Search._spread`): where a plain attempt puts a can down where
    the arm happens to be, a spreading one also tries it elsewhere, ranked alike, the
    farthest placement first. With `spread_first`, every attempt spreads: attempt 0 breaks
    ties by fewer steps first (a can put down where the arm stands before one carried
    further; the heuristic sees a placement that leaves no room for the cans to come),
    later ones by the farthest placement, then at random; without it, attempt 0 is plain.
    `commit` is the alternative of the goal (an index into the heuristic's `alternatives`: a
    target shelf) the attempt is committed to, or None (`Search._committed_to` chooses it).
    `bound` is the best plan's length so far: no state as far from the start is kept.
    `lowest` is the lowest h the attempt reached.
    """

    def __init__(self, index: int, seed: int, bound: int | None, spread_first: bool = True,
                 commit: int | None = None) -> None:
        self.index = index
        self.bound = bound
        self.spreads = spread_first or index > 0
        self.randomised = index >= 1
        self.commit = commit
        self.rng = np.random.default_rng((seed, index))
        self.lowest = np.inf

    def tie(self, node: Node) -> tuple[float, float]:
        """The tie-breaker among entries of equal h: in attempt 0 fewer steps, then the farthest spread placement; in a
        randomised attempt the farthest spread placement, then at random."""
        spread = -node.displacement if self.spreads else 0.0
        if self.randomised:
            return spread, self.rng.random()
        return float(node.g), spread


@dataclass
class SearchResult:
    """The plan the search found (the shortest over its attempts), as primitive steps, and what finding it cost.

    `attempts` has one entry per attempt (why it stopped, its plan's steps, the alternative it
    committed to); `first_plan_seconds` is when the first plan was found, before any anytime attempts.
    """

    macros: list[tuple[Step, ...]]
    expanded: int
    generated: int
    seconds: float
    resampled: int = 0
    refined: int = 0
    varied: int = 0
    attempts: list[dict] = field(default_factory=list)
    first_plan_seconds: float = 0.0

    @property
    def steps(self) -> list[Step]:
        """The plan's primitive steps."""
        return [step for macro in self.macros for step in macro]


class SearchFailed(PlanningError):
    """The search ended without a plan; `info` says what it spent (expansions, seconds, why it stopped)."""

    def __init__(self, message: str, info: dict) -> None:
        super().__init__(message)
        self.info = info


class Search:
    """GBFS on h, restarted in attempts that break its ties differently (`Attempt`), whose successors are generated
    lazily, cheapest first.

    Expanding a state applies every boolean alone and samples moves for the booleans
    that do nothing (one batch each). The rest comes later, as entries of the same
    frontier ranked behind every fresh state of the same h: moves before the booleans
    that worked alone (another place to put a can down), then fresh samples for what
    sampling missed (`retries` times). JaxPlan's gradient gets a state's requests last,
    from a queue of its own that is served only when the cheap frontier is empty: it is
    paid only where sampling failed, and only when the search has nothing cheaper to do.
    Once `plateau` expansions have brought no better h, each batch takes `plateau_batch` entries.
    """

    def __init__(self, task: Task, dynamics: Dynamics, heuristic: Heuristic, proposer: MoveProposer,
                 options: TampOptions, seed: int = 0) -> None:
        self.task = task
        self.dynamics = dynamics
        self.heuristic = heuristic
        self.proposer = proposer
        self.options = options
        self.seed = seed
        self.move_successors = options.move_successors or not task.booleans
        self.gradient = proposer.iterations > 0

    def run(self, start: State) -> SearchResult:
        """Searches from `start` in attempts until a plan is found and the anytime window has closed, or the budget
        runs out; SearchFailed (a PlanningError) when no attempt found one.

        Where an attempt stalls (`stall` expansions without a better h) and restarts are on,
        the search restarts from `start` with the next kind of attempt (`Attempt`). Once a
        plan is found, attempts go on while the anytime window lasts (`improve` times the
        time to the first plan), bounded by the best plan's length.
        """
        started = time.perf_counter()
        deadline = started + self.options.time_limit
        self._counts = {EXPAND: 0, VARY: 0, SAMPLE: 0, GRADIENT: 0}
        self._generated = 0
        self._last_stage = (EXPAND, 0.0)
        best: Node | None = None
        first_plan = None
        attempts: list[dict] = []
        order = self._alternatives(start)
        lowest: dict[int, float] = {}  # per alternative, the lowest h its committed attempts reached
        while True:
            bound = best.g if best is not None else None
            attempt = Attempt(len(attempts), self.seed, bound, self.options.spread_first,
                              self._committed_to(len(attempts), order, lowest))
            goal, stopped = self._attempt(start, attempt, deadline, started)
            if attempt.commit is not None:
                lowest[attempt.commit] = min(lowest.get(attempt.commit, np.inf), attempt.lowest)
            attempts.append({"stopped": stopped, "steps": goal.g if goal is not None else None}
                            | ({"committed": attempt.commit} if attempt.commit is not None else {}))
            if goal is not None and (best is None or goal.g < best.g):
                best = goal
                first_plan = first_plan if first_plan is not None else time.perf_counter() - started
            if stopped in (TIME, BUDGET):
                break
            if best is not None:
                if time.perf_counter() - started >= first_plan * (1.0 + self.options.improve):
                    break
            elif not self.options.restarts:
                break
        seconds = time.perf_counter() - started
        if best is not None:
            return self._result(best, seconds, attempts, first_plan)
        counts = self._counts
        reason = self._reason(attempts[-1]["stopped"], counts)
        info = {"expanded": counts[EXPAND], "varied": counts[VARY], "resampled": counts[SAMPLE], "refined": counts[GRADIENT],
                "generated": self._generated, "seconds": seconds, "stopped": reason, "attempts": attempts}
        if seconds > self.options.time_limit + 1.0:
            # A stage is not interrupted: say which one ran past the limit, and for how long it ran.
            stage, stage_seconds = self._last_stage
            info["overrun"] = {"seconds": seconds - self.options.time_limit, "stage": stage, "stage_seconds": stage_seconds,
                               "why": "a gradient batch runs to its end, and a process's first one includes the relaxed "
                                      "model's trace and compile" if stage == GRADIENT else "one stage ran long"}
        raise SearchFailed(f"{self.task.instance_path}: the search found no plan: {reason} "
                           f"({counts[EXPAND]} states expanded in {seconds:.1f} s, {len(attempts)} attempts)", info)

    @staticmethod
    def _committed_to(index: int, order: list[int] | None, lowest: dict[int, float]) -> int | None:
        """The alternative attempt `index` commits to: none for attempts 0 and 1; then every alternative once, the
        second cheapest at the start first and the cheapest last; after that, every other attempt the one whose
        committed attempts came closest to it (the lowest h; the cheaper at the start among equals), and the next in
        turn between them.

        Where the cheapest alternative needs what h does not count (cans moved out of the way), the
        uncommitted attempts stall on it, and another alternative may not. Which one, and whether its
        attempt gets through, depends on the samples it draws: the one that came closest gets more
        tries than the others, none is left out."""
        if not order or index < 2:
            return None
        if index < 2 + len(order) or index % 2 or not lowest:
            return order[(index - 1) % len(order)]
        return min(lowest, key=lambda alternative: (lowest[alternative], order.index(alternative)))

    def _alternatives(self, start: State) -> list[int] | None:
        """The heuristic's alternatives of the goal, cheapest at `start` first; None where it has none."""
        alternatives = getattr(self.heuristic, "alternatives", None)
        values = alternatives(batch_states([start], self.task.state_names, 1)) if alternatives else None
        if values is None or values.shape[1] < 2:
            return None
        return [int(i) for i in np.argsort(values[0], kind="stable")]

    def _h(self, states: dict) -> np.ndarray:
        """h of the current attempt: the heuristic, or its committed alternative."""
        if self._commit is None:
            return self.heuristic(states)
        return self.heuristic.alternatives(states)[:, self._commit]

    def _reason(self, stopped: str, counts: dict) -> str:
        """Why the search ended, in words, from the last attempt's reason."""
        if stopped == TIME:
            return f"time limit of {self.options.time_limit:g} s reached"
        if stopped == BUDGET:
            return f"budget spent ({counts[EXPAND]} expansions)"
        if stopped == STALLED:
            return f"stalled ({self.options.stall} expansions without a better h)"
        return "no state left to expand"

    def _attempt(self, start: State, attempt: Attempt, deadline: float, started: float) -> tuple[Node | None, str]:
        """One GBFS from `start`: (the goal node or None, why it ended: GOAL, TIME, BUDGET, STALLED or EMPTY)."""
        task, counts = self.task, self._counts
        self._commit = attempt.commit
        self._spreads = attempt.spreads and self.options.spread > 0
        root = Node(start, 0, float(self._h(batch_states([start], task.state_names, 1))[0]), None, ())
        counter = itertools.count()
        frontier = [(root.h, 0, (0.0, 0.0), next(counter), EXPAND, root)]
        # JaxPlan's gradient costs a second where a sampling costs milliseconds (minutes for its first
        # compile on a loaded machine): its requests wait in a queue of their own, served when the
        # cheap frontier runs dry.
        gradient_queue: list = []
        seen = {state_key(task, start): 0}
        attempt.lowest, since_better = root.h, 0
        last_report = time.perf_counter()
        stall = self.options.stall if self.options.restarts else None
        while frontier or gradient_queue:
            if counts[EXPAND] >= self.options.max_expansions:
                return None, BUDGET
            if time.perf_counter() > deadline:
                return None, TIME
            if stall is not None and since_better >= stall:
                return None, STALLED
            use_gradient = bool(gradient_queue) and not frontier
            queue = gradient_queue if use_gradient else frontier
            stage = queue[0][4]
            batch = []
            # On a plateau the next best entries are about as promising as the best, and a batch of two costs
            # about the program calls of one: the search widens there.
            width = self.options.expand_batch if since_better < self.options.plateau else self.options.plateau_batch
            while queue and queue[0][4] == stage and len(batch) < width:
                batch.append(heapq.heappop(queue)[-1])
            counts[stage] += len(batch)
            since_better += len(batch) if stage == EXPAND else 0
            stage_started = time.perf_counter()
            children = self._stage(stage, batch, deadline)
            if stage == EXPAND and attempt.spreads:
                children += self._spread(batch, attempt.rng)
                children.sort(key=lambda c: (-(c[1] > 0), c[0].g))
            self._last_stage = (stage, time.perf_counter() - stage_started)
            for child, reward in children:
                self._generated += 1
                if attempt.bound is not None and child.g >= attempt.bound:
                    continue
                if reward > 0:
                    return child, GOAL
                key = state_key(task, child.state)
                if key in seen and seen[key] <= child.g:
                    continue
                seen[key] = child.g
                if child.h < attempt.lowest:
                    attempt.lowest, since_better = child.h, 0
                heapq.heappush(frontier, (child.h, 0, attempt.tie(child), next(counter), EXPAND, child))
            for node in batch:
                follow_up = self._follow_up(node)
                if follow_up is not None:
                    entry = (node.h, follow_up[0], attempt.tie(node), next(counter), follow_up[1], node)
                    # Moves alone (a domain without booleans) have no cheaper source of direction than the gradient.
                    aside = follow_up[1] == GRADIENT and None not in node.pending
                    heapq.heappush(gradient_queue if aside else frontier, entry)
            if self.options.progress and time.perf_counter() - last_report > 2.0:
                last_report = time.perf_counter()
                print(f"[jaxplan] search: attempt {attempt.index}, {counts[EXPAND]} expanded, {self._generated} generated, "
                      f"best h {attempt.lowest:g}, {last_report - started:.1f} s", file=sys.stderr)
        return None, EMPTY

    def _follow_up(self, node: Node) -> tuple[int, str] | None:
        """What to try next from a node: (tier, stage), or None when all is spent."""
        if node.working and not node.varied and self.options.variants:
            node.varied = True
            return 1, VARY
        booleans = [b for b in node.pending if b is not None]
        if booleans and node.attempts < self.options.retries:
            node.attempts += 1
            return 1 + node.attempts, SAMPLE
        if node.pending and self.gradient and not node.refined:
            node.refined = True
            return self.options.retries + 2, GRADIENT
        return None

    def _result(self, goal: Node, seconds: float, attempts: list[dict], first_plan: float) -> SearchResult:
        """The plan that ends at `goal`, with what the whole search spent."""
        macros, node = [], goal
        while node.parent is not None:
            macros.insert(0, node.steps)
            node = node.parent
        counts = self._counts
        return SearchResult(macros, counts[EXPAND], self._generated, seconds, counts[SAMPLE], counts[GRADIENT],
                            counts[VARY], attempts, first_plan)

    def _stage(self, stage: str, nodes: list[Node], deadline: float) -> list[tuple[Node, float]]:
        """The children one stage finds for `nodes` (each with the reward of its step, goal-reaching first);
        each node's `pending` is left with the requests still unmet."""
        task = self.task
        found: list[tuple[Node, list[Step], State, float]] = []
        if stage == EXPAND:
            requests: list[tuple[Node, BooleanAction | None]] = []
            if task.booleans:
                rows = [(node, b) for node in nodes for b in task.booleans]
                # The rates sampling and spreading read at the nodes come out of the same batch.
                works, nxt, reward = self._macro_rows([(n.state, None, b) for n, b in rows], [n.state for n in nodes])
                for i, (node, b) in enumerate(rows):
                    if works[i]:
                        after = state_row(nxt, i)
                        found.append((node, [Step(booleans=(b,))], after, float(reward[i])))
                        node.working.append(b)
                        node.working_after.append(after)
                    else:
                        requests.append((node, b))
            if self.move_successors:
                requests += [(node, None) for node in nodes]
        elif stage == VARY:
            requests = [(node, b) for node in nodes for b in node.working]
        else:
            requests = [(node, b) for node in nodes for b in node.pending if stage == GRADIENT or b is not None]
        if stage == VARY:
            proposals = self.proposer.sample([(node.state, b) for node, b in requests], variants=True)
        elif stage == GRADIENT:
            proposals = self.proposer.refine([(node.state, b) for node, b in requests], deadline)
        else:
            # A state's first expansion leaves snapping to its first resample (if the search comes back):
            # most failed requests are booleans no move enables, and snapping them costs more than sampling.
            # Spreading reads the rates at the states the booleans alone leave: out of the sampling batch.
            spread_from = [a for n in nodes for a in n.working_after] if stage == EXPAND and self._spreads else []
            proposals = self.proposer.sample([(node.state, b) for node, b in requests],
                                             snap_failed=stage != EXPAND or self.options.expand_snaps, rates_of=spread_from)
        for node in nodes if stage != VARY else ():
            node.pending = [b for b in node.pending if b is None and stage == SAMPLE]
        for (node, b), moves in zip(requests, proposals) if stage != VARY else ():
            # [] : tried and found nothing; None: screened out, no move can matter.
            # A move alone is left for the gradient whatever sampling found.
            if moves == [] or (b is None and stage == EXPAND):
                node.pending.append(b)
        macro_rows = [(node, proposal, b) for (node, b), moves in zip(requests, proposals) for proposal in moves or ()]
        # Sampling's proposals come with their outcome (from the batch that judged them); the gradient's are judged here.
        unjudged = [(n.state, p.move, b) for n, p, b in macro_rows if p.outcome is None]
        works, nxt, reward = self._macro_rows(unjudged) if unjudged else (None, None, None)
        row = 0
        for node, proposal, boolean in macro_rows:
            if proposal.outcome is None:
                outcome = (state_row(nxt, row), float(reward[row])) if works[row] else None
                row += 1
            else:
                outcome = proposal.outcome
            if outcome is not None:
                steps = [Step(move=proposal.move, origin=proposal.source)]
                steps += [Step(booleans=(boolean,))] if boolean is not None else []
                found.append((node, steps, *outcome))
        return self._children(found)

    def _children(self, found: list[tuple[Node, list[Step], State, float]],
                  displacements: list[float] | None = None) -> list[tuple[Node, float]]:
        """Nodes for (parent, steps, state, reward) found, with their h, goal-reaching first."""
        if not found:
            return []
        h = self._h(batch_states([f[2] for f in found], self.task.state_names, len(found)))
        displacements = displacements or [0.0] * len(found)
        children = [(Node(state, node.g + len(steps), float(h[i]), node, tuple(steps), displacement=displacements[i]), reward)
                    for i, (node, steps, state, reward) in enumerate(found)]
        # A goal reached by fewer steps wins over one reached by more.
        return sorted(children, key=lambda c: (-(c[1] > 0), c[0].g))

    def _spread(self, nodes: list[Node], rng: np.random.Generator) -> list[tuple[Node, float]]:
        """Children of a spreading attempt: up to `spread` moves before each boolean that works alone and freezes
        where a move leaves a fluent (`frozen_entries`), each landing that fluent elsewhere.

        The moves are the proposer's cold samples (aimed uniformly over the instance's range)
        and their snapped variants: a spread of places to do the boolean at (put a can down,
        edge to edge with another where snapped), not the shortest move the proposer prefers.
        The farthest placement is kept, and the rest at random. A boolean after which the
        move left no trace (retracting resets the arm's depth) is not spread.
        """
        requests = [(node, b) for node in nodes for b in node.working]
        dims = self.dynamics.dims
        if not requests or dims == 0 or self.options.spread == 0:
            return []
        names = self.task.state_names
        afters = [after for node in nodes for after in node.working_after]
        alone = batch_states(afters, names, len(requests))
        rates = self.proposer.sensitivities
        frozen = frozen_entries(rates([n.state for n, _ in requests])[1], rates(afters)[1])
        requests = [(r, request) for r, request in enumerate(requests) if frozen[r].any()]
        if not requests:
            return []
        asked = [(node.state, b) for _, (node, b) in requests]
        drawn = self.proposer.cold_samples(asked)
        # Snapped variants land a fluent exactly on a landmark (edge to edge with another can).
        judged = self.proposer.judged(asked, drawn, [True] * len(asked))
        k = self.proposer.samples
        batch_rows = [np.concatenate([np.arange(i * k, (i + 1) * k), snapped]) for i, snapped in enumerate(judged.snapped)]
        bounds = np.concatenate([[0], np.cumsum([len(r) for r in batch_rows])])
        order = np.concatenate(batch_rows)
        moves, works, reward = judged.moves[order], judged.works[order], judged.reward[order]
        nxt = {n: v[order] for n, v in judged.nxt.items()}
        origins = [o for d, s in zip(drawn, judged.snapped) for o in ["sampling"] * len(d) + ["snapping"] * len(s)]
        landed = real_entries(self.dynamics, nxt)
        without = real_entries(self.dynamics, alone)
        found, displacements = [], []
        for i, (r, (node, boolean)) in enumerate(requests):
            rows = np.arange(bounds[i], bounds[i + 1])
            displacement = np.linalg.norm(landed[rows][:, frozen[r]] - without[r, frozen[r]], axis=1)
            candidates = rows[works[rows] & (displacement > SPREAD_GAP)]
            if not len(candidates):
                continue
            # The farthest placement, and the rest at random.
            farthest = candidates[np.argmax(displacement[candidates - bounds[i]])]
            others = rng.permutation(candidates[candidates != farthest])[:self.options.spread - 1]
            for row in [farthest, *others]:
                steps = [Step(move=moves[row], origin=origins[row]), Step(booleans=(boolean,))]
                found.append((node, steps, state_row(nxt, int(row)), float(reward[row])))
                displacements.append(float(displacement[row - bounds[i]]))
        return self._children(found, displacements)

    def _macro_rows(self, rows: list[tuple[State, np.ndarray | None, BooleanAction | None]], rates_of: list[State] = ()):
        """Exact macro steps (state, move or None, boolean or None) as one batch: (works, next states, rewards); the
        rates at the states of `rates_of` are read off the same batch and kept."""
        task, dyn = self.task, self.dynamics
        states = batch_states([r[0] for r in rows], task.state_names, len(rows))
        moves = np.zeros((len(rows), dyn.dims))
        booleans = {n: np.zeros((len(rows),) + task.action_shape(n), bool) for n in dyn.boolean_names}
        has_boolean = np.zeros(len(rows), bool)
        for i, (_, move, boolean) in enumerate(rows):
            if move is not None:
                moves[i] = move
            if boolean is not None:
                booleans[boolean.name][(i,) + boolean.index] = True
                has_boolean[i] = True
        works, nxt, reward, _, _ = self.proposer.sensitivities.macro(states, moves, booleans, has_boolean, list(rates_of))
        return works, nxt, reward

