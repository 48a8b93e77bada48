"""A sweep's results file: one JSON line per finished run, so an interrupted sweep resumes where it stopped."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Iterable, Mapping

from tamp_mj.errors import RecordError
from tamp_mj.experiments.record_shape import record_problem


def run_key(spec: Mapping[str, Any]) -> str:
    """The identity of a run: its spec, with keys sorted, as one JSON string."""
    return json.dumps(dict(spec), sort_keys=True)


def read_records(path: Path) -> list[dict[str, Any]]:
    """Every complete line of a results file; a line cut off by an interruption is skipped."""
    if not path.is_file():
        return []
    records = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return records


def read_results(path: Path) -> tuple[list[dict[str, Any]], list[int]]:
    """A results file as a report reads it: its records, and the numbers of the lines that are no JSON
    (cut off, overwritten); RecordError naming the line and the field for a JSON line that is no run's record."""
    if not path.is_file():
        return [], []
    records, unreadable = [], []
    for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            unreadable.append(number)
            continue
        problem = record_problem(record)
        if problem is not None:
            raise RecordError(path, number, *problem)
        records.append(record)
    return records, unreadable


def repair(path: Path) -> int:
    """Removes a last line that an interruption cut off (it has no newline and is no JSON); returns the bytes removed."""
    if not path.is_file():
        return 0
    data = path.read_bytes()
    if not data or data.endswith(b"\n"):
        return 0
    start = data.rfind(b"\n") + 1
    try:
        json.loads(data[start:])
    except ValueError:
        os.truncate(path, start)
        return len(data) - start
    # A whole record whose newline was lost: keep it, end the line.
    with path.open("ab") as handle:
        handle.write(b"\n")
    return 0


def done_keys(path: Path) -> set[str]:
    """The keys of the runs a results file already holds."""
    return {run_key(record["spec"]) for record in read_records(path) if "spec" in record}


def append_record(path: Path, record: Mapping[str, Any]) -> None:
    """Appends one run's record as a line and flushes it to disk."""
    path.parent.mkdir(parents=True, exist_ok=True)
    # A line cut off by an interruption must not swallow the next record.
    torn = path.is_file() and path.stat().st_size > 0 and not path.read_bytes().endswith(b"\n")
    with path.open("a", encoding="utf-8") as handle:
        handle.write(("\n" if torn else "") + json.dumps(dict(record), sort_keys=True) + "\n")
        handle.flush()


def pending(specs: Iterable[Mapping[str, Any]], path: Path) -> list[dict[str, Any]]:
    """The specs whose runs are not in the results file yet, in order, without duplicates."""
    done, seen, todo = done_keys(path), set(), []
    for spec in specs:
        key = run_key(spec)
        if key not in done and key not in seen:
            seen.add(key)
            todo.append(dict(spec))
    return todo
