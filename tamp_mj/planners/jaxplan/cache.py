"""JAX's persistent compilation cache, kept in the user's cache directory."""

from __future__ import annotations

import os
from pathlib import Path

import jax


def cache_dir() -> Path:
    """Where compiled XLA programs are kept: $TAMP_MJ_JAX_CACHE, else $XDG_CACHE_HOME/tamp_mj/jax."""
    explicit = os.environ.get("TAMP_MJ_JAX_CACHE")
    if explicit:
        return Path(explicit)
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return base / "tamp_mj" / "jax"


def enable_compilation_cache() -> Path:
    """Turns the persistent cache on for this process and returns its directory."""
    path = cache_dir()
    path.mkdir(parents=True, exist_ok=True)
    jax.config.update("jax_compilation_cache_dir", str(path))
    # JaxPlan's programs compile in seconds each; the default thresholds would skip some of them.
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    return path
