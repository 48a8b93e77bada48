"""pyRDDLGym-jax's planner and logic modules, imported without the noise of its optional dashboard."""

from __future__ import annotations

import contextlib
import io
import warnings

# pyRDDLGym-jax prints a warning and a full traceback on import when its
# optional dashboard (the `dash` package) is missing; tamp_mj never uses the
# dashboard, so that output would only alarm users. A real import error still
# raises.
with contextlib.redirect_stderr(io.StringIO()), warnings.catch_warnings():
    warnings.filterwarnings("ignore", message="Failed to load the dashboard")
    from pyRDDLGym_jax.core import logic, planner

__all__ = ["logic", "planner"]
