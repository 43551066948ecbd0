"""Shared test set-up: the persistent compilation cache in the repository's .jax_cache (the CLI's
subprocesses share it), float64 JAX (enginelab sets both on import)."""

import os
from pathlib import Path

os.environ.setdefault("ENGINELAB_CACHE_DIR", str(Path(__file__).resolve().parent.parent / ".jax_cache"))

import enginelab  # noqa: E402, F401  (switches on float64 and the cache)
