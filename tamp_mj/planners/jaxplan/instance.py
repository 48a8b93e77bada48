"""A planning copy of an instance with a finite max-nondef-actions, seen by the JaxPlan compiler only."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

from tamp_mj.errors import PlanningError
from tamp_mj.planners.jaxplan.cache import cache_dir

_LIMIT = re.compile(r"max-nondef-actions\s*=\s*[^;]+;")


def limited_instance(instance_path: Path, max_nondef_actions: int) -> Path:
    """A copy of the instance text with max-nondef-actions = `max_nondef_actions`, in the cache directory.

    pyRDDLGym-jax then projects the plan's soft booleans onto at most that many
    true ones (it counts boolean actions only). The exact simulator keeps the
    original instance, whose unlimited concurrency the domain resolves itself.
    """
    if max_nondef_actions < 1:
        raise PlanningError(f"max-nondef-actions must be at least 1, got {max_nondef_actions}")
    text = instance_path.read_text(encoding="utf-8")
    limited, count = _LIMIT.subn(f"max-nondef-actions = {max_nondef_actions};", text)
    if count != 1:
        raise PlanningError(f"{instance_path}: expected one max-nondef-actions line, found {count}")
    # Named by content, so an edited instance never reuses a stale copy.
    digest = hashlib.sha256(limited.encode("utf-8")).hexdigest()[:12]
    path = cache_dir().parent / "instances" / f"{instance_path.stem}_nondef{max_nondef_actions}_{digest}.rddl"
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        # Written whole, then renamed: a parallel worker never reads half a file.
        partial = path.with_suffix(f".{hashlib.sha256(str(id(text)).encode()).hexdigest()[:6]}.tmp")
        partial.write_text(limited, encoding="utf-8")
        partial.replace(path)
    return path
