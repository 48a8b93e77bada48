"""Stored programs: the planner's compiled batch programs kept on disk and loaded by later processes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import uuid
from pathlib import Path

import jax.numpy as jnp
import numpy as np

from tamp_mj.planners.tamp.stored_program import StoredProgram, programs_dir

ROOT = Path(__file__).resolve().parent.parent


def _scaled(x, factor):
    return jnp.sin(x) * factor


def test_a_stored_program_is_compiled_once_and_a_new_one_with_its_key_loads_it_with_identical_results(tmp_path, monkeypatch):
    monkeypatch.setenv("TAMP_MJ_JAX_CACHE", str(tmp_path))
    key = (uuid.uuid4().hex,)  # a key no earlier run filed, in JAX's cache either
    x = np.linspace(0.0, 3.0, 7, dtype=np.float32)
    first = StoredProgram("scaled", _scaled, key)
    expected = np.asarray(first(x, np.float32(2.0)))
    assert (first.compiled, first.loaded) == (1, 0)
    assert len(list(programs_dir().glob("scaled-*.bin"))) == 1
    again = StoredProgram("scaled", _scaled, key)
    got = np.asarray(again(x, np.float32(2.0)))
    assert (again.compiled, again.loaded) == (0, 1)
    assert np.array_equal(got, expected)
    # Another signature is another binary.
    again(np.zeros(3, np.float32), np.float32(1.0))
    assert again.compiled == 1 and len(list(programs_dir().glob("scaled-*.bin"))) == 2


_DAMAGED_CHILD = textwrap.dedent("""
    import uuid
    import jax.numpy as jnp
    import numpy as np
    from tamp_mj.planners.tamp.stored_program import StoredProgram, programs_dir

    def scaled(x, factor):
        return jnp.sin(x) * factor

    key = (uuid.uuid4().hex,)
    x = np.arange(5, dtype=np.float32)
    expected = np.asarray(StoredProgram("scaled", scaled, key)(x, np.float32(3.0)))
    (path,) = programs_dir().glob("scaled-*.bin")
    path.write_bytes(b"not a program")
    program = StoredProgram("scaled", scaled, key)
    assert np.array_equal(np.asarray(program(x, np.float32(3.0))), expected)
    assert (program.compiled, program.loaded) == (1, 0)
    assert path.read_bytes() != b"not a program"
    print("ok")
""")


def test_a_damaged_stored_program_is_compiled_afresh_and_filed_again(tmp_path):
    # In a process of its own: where an earlier test has turned JAX's persistent cache on, the
    # afresh compile is JAX's cached binary, which is not filed again (see stored_program._store).
    env = {**os.environ, "TAMP_MJ_JAX_CACHE": str(tmp_path), "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-c", _DAMAGED_CHILD], capture_output=True, text=True, cwd=ROOT, env=env,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "ok"


_CHILD = textwrap.dedent("""
    import json, sys
    import numpy as np
    from tamp_mj import load_problem
    from tamp_mj.planners.tamp.dynamics import Dynamics
    from tamp_mj.planners.tamp.task import Task
    from macro_rows import random_macro_rows

    problem = load_problem(1)
    task = Task.from_model(problem.model, problem.domain_path, problem.instance_path)
    dynamics = Dynamics(task, 1.0)
    rng = np.random.default_rng(0)
    states, moves, booleans = random_macro_rows(task, dynamics, 32, rng)
    works, nxt, reward, _, _ = dynamics.macro(states, moves, booleans, rng.random(32) < 0.7)
    programs = dynamics._programs
    print(json.dumps({"loaded": programs._macro.program.loaded + programs._step.program.loaded,
                      "compiled": programs._macro.program.compiled + programs._step.program.compiled,
                      "works": works.tolist(), "reward": reward.tolist(),
                      "next": {n: np.asarray(v, float).tolist() for n, v in nxt.items()}}))
""")


def test_a_new_process_runs_the_dynamics_on_loaded_programs_and_gets_the_traced_ones_results_bit_for_bit(tmp_path):
    env = {**os.environ, "TAMP_MJ_JAX_CACHE": str(tmp_path / "cache"), "PYTHONPATH": os.pathsep.join((str(ROOT), str(ROOT / "tests")))}

    def child() -> dict:
        done = subprocess.run([sys.executable, "-c", _CHILD], capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout.splitlines()[-1])

    traced, loaded = child(), child()
    assert (traced["compiled"], traced["loaded"]) == (2, 0)
    assert (loaded["compiled"], loaded["loaded"]) == (0, 2)
    assert {k: loaded[k] for k in ("works", "reward", "next")} == {k: traced[k] for k in ("works", "reward", "next")}
