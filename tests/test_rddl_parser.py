"""The RDDL parser is built under a lock: a process does not read the grammar tables while another writes them."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time
from pathlib import Path

from tamp_mj.rddl_parser import built_parser

ROOT = Path(__file__).resolve().parents[1]


def test_a_parser_build_waits_while_another_process_holds_the_tables_lock():
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent("""
        import sys, time
        from tamp_mj.rddl_parser import _tables_lock
        with _tables_lock():
            print("held", flush=True)
            time.sleep(1.5)
    """)], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        started = time.perf_counter()
        parser = built_parser()
        waited = time.perf_counter() - started
    finally:
        holder.wait(timeout=30)
    assert waited >= 1.0, f"built in {waited:.2f} s while the lock was held"
    assert parser.parse((ROOT / "rddl" / "domain.rddl").read_text() + (ROOT / "rddl" / "instance0.rddl").read_text())
