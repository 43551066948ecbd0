"""Shared test set-up: float64 JAX (enginelab sets it on import) and a persistent compile cache."""

from pathlib import Path

import jax

import enginelab  # noqa: F401  (switches on float64)

jax.config.update("jax_compilation_cache_dir", str(Path(__file__).resolve().parent.parent / ".jax_cache"))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.5)
