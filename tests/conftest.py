"""Shared fixtures: the paper's instances, loaded once per session."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from tamp_mj import load_problem  # noqa: E402


@pytest.fixture(scope="session")
def instance0():
    return load_problem(0)


@pytest.fixture(scope="session")
def instance0_stochastic():
    return load_problem(0, "stochastic")
