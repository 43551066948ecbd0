"""Shared test set-up: the persistent compilation cache in the repository's .jax_cache (the CLI's
subprocesses share it), float64 JAX (enginelab sets both on import), and quick compilation."""

import os
from pathlib import Path

os.environ.setdefault("ENGINELAB_CACHE_DIR", str(Path(__file__).resolve().parent.parent / ".jax_cache"))
# The suite's time goes mostly into compiling (each test's models are new to it), little into
# running them: compiled with LLVM's optimisation off, it takes a fifth less (the CLI's subprocesses
# inherit this). It changes no arithmetic (XLA's CPU backend does no fast-math either way); users'
# runs and the benchmarks compile fully optimised.
os.environ.setdefault("XLA_FLAGS", "--xla_backend_optimization_level=0")

import enginelab  # noqa: E402, F401  (switches on float64 and the cache)
