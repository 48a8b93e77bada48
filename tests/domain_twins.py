"""The documented differences between a domain file and its twins, as substitutions on the base file's code.

A twin (a stochastic domain, a planning variant) is its base file word for word except for what its
header documents. Applying that substitution to the base and comparing whole lines of code with the
twin catches an edit made to one file of a pair and not to the other: a gate, a rule, a declaration.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Callable

# domain.rddl and domain_stochastic.rddl as they were with `single-action = (boolean-actions == 1)`,
# moves gated by `boolean-actions == 0`, and the safe position tested at MIN_Y: a pair of twins too.
DATA = Path(__file__).parent / "data"
COUNT_GATE = {"deterministic": DATA / "domain_count_gate.rddl", "stochastic": DATA / "domain_stochastic_count_gate.rddl"}

SAFE_POSITION = r"SAFE_POSITION_Y : \{ non-fluent, real, default = \S+ \};"
"""The last parameter of every domain: the twins declare their own parameters after it."""


def code_lines(text: str) -> list[str]:
    """A domain file's lines of code: comment and blank lines dropped, each line's spaces collapsed."""
    lines = (" ".join(line.split()) for line in text.splitlines())
    return [line for line in lines if line and not line.startswith("//")]


def stochastic_twin(base: str, tip_to_can: str) -> list[str]:
    """The stochastic twin's code as its header documents it: a nonzero move lands at a sample of
    Normal(intended, MOVE_VARIANCE), and a pick-up succeeds with probability 1 - PICK_UP_DECAY *
    `tip_to_can` clamped to [0, 1]."""
    lines = code_lines(base)
    lines = _substitute(lines, SAFE_POSITION, lambda match: [
        match.group(0),
        "MOVE_VARIANCE : { non-fluent, real, default = 1.0 };",
        "PICK_UP_DECAY : { non-fluent, real, default = 0.5 };",
    ])
    lines = _substitute(lines, r"pick-up-conditions\(can\) : \{ interm-fluent, bool \};", lambda match: [
        match.group(0), "pick-up-probability(can) : { interm-fluent, real };",
    ])
    lines = _substitute(lines, r"d([xy]) = (?:if \((?P<gate>.+)\) then move_\1 else 0\.0|move_\1);", _noisy_move, count=2)
    return _substitute(lines, r"pick-up-success\(\?c\) = pick-up-conditions\(\?c\);", lambda match: [
        "pick-up-probability(?c) = max[0.0, min[1.0,",
        f"1.0 - PICK_UP_DECAY * ({tip_to_can})]];",
        "pick-up-success(?c) = if (pick-up-conditions(?c)) then Bernoulli(pick-up-probability(?c)) else false;",
    ])


def planning_twin(base: str) -> list[str]:
    """The planning variant's code as its header documents it: PROGRESS_WEIGHT, and the goal reward plus
    PROGRESS_WEIGHT for every boolean action whose conditions hold."""
    lines = _substitute(code_lines(base), SAFE_POSITION, lambda match: [
        match.group(0), "PROGRESS_WEIGHT : { non-fluent, real, default = 0.1 };",
    ])
    return _substitute(lines, r"reward = (?P<goal>.+);", lambda match: [
        f"reward = ({match['goal']})",
        "+ PROGRESS_WEIGHT * (extend-conditions + retract-conditions",
        "+ (sum_{?c : can} [pick-up-conditions(?c) + put-down-conditions(?c)])",
        "+ (sum_{?s1 : shelf, ?s2 : shelf} [change-shelf-conditions(?s1, ?s2)]));",
    ])


def _noisy_move(match: re.Match) -> list[str]:
    axis, gate = match.group(1), match["gate"]
    moved = f"(move_{axis} ~= 0.0)"
    condition = f"(({gate}) ^ {moved})" if gate else moved
    return [f"d{axis} = if {condition} then Normal(move_{axis}, MOVE_VARIANCE) else 0.0;"]


def _substitute(lines: list[str], pattern: str, replacement: Callable[[re.Match], list[str]], count: int = 1) -> list[str]:
    """`lines` with each line that `pattern` matches whole replaced; AssertionError unless exactly `count` do."""
    result, found = [], 0
    for line in lines:
        match = re.fullmatch(pattern, line)
        if match is None:
            result.append(line)
        else:
            found += 1
            result += replacement(match)
    assert found == count, f"the documented substitution expects {count} lines matching {pattern!r}, the base file has {found}"
    return result
