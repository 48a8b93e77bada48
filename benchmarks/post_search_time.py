"""jaxplan's time after the search (cutting detours, tidying, merging, the pyRDDLGym replay) per instance of a class.

    python benchmarks/post_search_time.py 4x16 --count 6 --out /tmp/post_4x16.json

One process plans the first `--count` instances of a class of tamp_vs_reference.py
(30 s search limit) and writes, per instance, the plan's actions, its length, the search's
seconds and the seconds after it (planning time less the time to the first plan).
Run it from two checkouts and compare the files: the actions tell whether the plans are
the same, the seconds what the passes cost.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))


def main() -> None:
    """Plans the instances and writes one record each."""
    from tamp_mj import load_problem
    from tamp_mj.planners import get_planner
    from tamp_vs_reference import CLASSES, instances

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("klass", choices=CLASSES)
    parser.add_argument("--count", type=int, default=6)
    parser.add_argument("--out", required=True)
    parser.add_argument("--folder", default=str(Path(tempfile.gettempdir()) / "post_search_instances"))
    args = parser.parse_args()
    jaxplan = get_planner("jaxplan")
    records = {}
    for instance in instances(args.klass, Path(args.folder), args.count, 1)[: args.count]:
        problem = load_problem(int(instance) if instance.isdigit() else instance)
        result = jaxplan(problem, None, 0, {"progress": False, "time_limit": 30})
        info = result.info
        records[Path(instance).name] = {
            "actions": [{k: (v if isinstance(v, bool) else float(v)) for k, v in sorted(a.items())} for a in result.actions],
            "steps": info["steps"], "search_seconds": info["search"]["seconds"],
            "post_search_seconds": result.plan_seconds - info["time_to_first_plan"],
        }
        print(f"{Path(instance).name}: {info['steps']} steps, search {info['search']['seconds']:.2f} s, "
              f"after it {records[Path(instance).name]['post_search_seconds']:.2f} s", file=sys.stderr)
    Path(args.out).write_text(json.dumps(records))
    print(f"median after the search: {statistics.median(r['post_search_seconds'] for r in records.values()):.2f} s")


if __name__ == "__main__":
    main()
