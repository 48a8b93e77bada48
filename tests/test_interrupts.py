"""Ctrl-C at any moment of a run stops it with status 130 and leaves the output directory as it was,
even where a library (JAX's garbage-collector callback) swallows the KeyboardInterrupt."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from tamp_mj import interrupts
from tamp_mj.output_dir import MANIFEST

ROOT = Path(__file__).resolve().parent.parent

SWALLOWED = """
import gc, signal, time
from tamp_mj import interrupts

def swallow(phase, info):
    if phase == "start":
        gc.callbacks.remove(swallow)
        signal.raise_signal(signal.SIGINT)  # the handler runs here, inside the callback, which drops its exception

with interrupts.catch_interrupts():
    started = time.perf_counter()
    try:
        gc.callbacks.append(swallow)
        garbage = [[] for _ in range(100_000)]  # enough allocations for an automatic collection
        while time.perf_counter() - started < 20:
            pass
        print("went on")
    except KeyboardInterrupt:
        print("interrupted")
"""


def test_a_ctrl_c_that_a_garbage_collector_callback_swallows_is_raised_again():
    done = subprocess.run([sys.executable, "-c", SWALLOWED], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert done.stdout.strip() == "interrupted", done.stderr


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def jax_loaded(pid: int) -> bool:
    """Whether the process has mapped jaxlib, which the run loads with the planner, before it plans."""
    try:
        return "/jaxlib/" in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/maps").is_file(), reason="needs Linux's /proc")
@pytest.mark.parametrize("delay", [0.0, 1.5])
def test_ctrl_c_while_jax_loads_and_compiles_stops_the_run_with_130_and_leaves_out_as_it_was(tmp_path, delay):
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.json").write_text('{"previous": true}')
    (out / MANIFEST).write_text(json.dumps({"files": ["report.json"], "directories": []}))
    before = snapshot(out)
    child = subprocess.Popen(
        [sys.executable, "-m", "tamp_mj.run", "instance=1", "--plan", "jaxplan", "render=false", f"out={out}"],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env={**os.environ, "MUJOCO_GL": "egl"},
    )
    try:
        # JAX's garbage-collector callback swallowed the interrupt while JAX loaded and compiled.
        deadline = time.monotonic() + 120
        while not jax_loaded(child.pid) and child.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(delay)
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=120)
    finally:
        child.kill()
    assert child.returncode == 130, err
    assert err.strip().splitlines()[-1].startswith("interrupted")
    assert snapshot(out) == before


def test_the_guards_do_nothing_outside_the_main_thread():
    errors = []

    def guarded():
        try:
            with interrupts.catch_interrupts(), interrupts.deferred():
                interrupts.check()
        except Exception as error:  # signal.signal raises ValueError outside the main thread
            errors.append(error)

    thread = threading.Thread(target=guarded)
    thread.start()
    thread.join()
    assert errors == []


def test_a_ctrl_c_that_pyrddlgym_turns_into_an_arithmetic_error_is_still_a_keyboard_interrupt():
    from tamp_mj.problem import load_problem
    from tamp_mj.simulator import Simulator

    simulator = Simulator(load_problem(0))
    before = simulator.state

    def pressed(*args):
        raise KeyboardInterrupt

    # pyRDDLGym evaluates `a - b` inside a bare `except:` that re-raises whatever happened as ArithmeticError.
    simulator.env.sampler.ARITHMETIC_OPS = {**simulator.env.sampler.ARITHMETIC_OPS, "-": pressed}
    with pytest.raises(KeyboardInterrupt):
        simulator.step({"move_x": 1.0})
    assert simulator.state == before and simulator.steps == 0


def test_an_error_raised_for_another_reason_is_left_as_it_is():
    try:
        raise ValueError("a bad number")
    except ValueError as error:
        interrupts.raise_hidden(error)  # does not raise
