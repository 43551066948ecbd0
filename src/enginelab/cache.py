"""enginelab's JAX settings: float64 and a persistent compilation cache.

Compiling a model takes seconds; XLA's persistent cache keeps the compiled program on disk, so the
next process that builds the same model (the same command line, the same parameters' structure)
loads it instead. The cache lives in the user's cache folder (``platformdirs``), for example
``~/.cache/enginelab/jax`` on Linux. The environment variable ``ENGINELAB_CACHE_DIR`` moves it
(a folder) or turns it off (``off``); in Python, :func:`configure_jax` does the same before the
first compilation. A cache entry that cannot be read is reported as a warning and compiled anew,
never fatal.

Nothing here imports JAX: when JAX is not loaded yet the settings go to the environment variables
JAX reads when it is imported.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ENVIRONMENT_VARIABLE = "ENGINELAB_CACHE_DIR"
_OFF = ("", "off", "none", "0", "false")
#: compilations faster than this are not worth a file (JAX's default is 1 s; a model takes 0.3-3 s)
MIN_COMPILE_TIME_S = 0.2


def cache_dir() -> Path | None:
    """The folder of the compilation cache: ``ENGINELAB_CACHE_DIR``, or the user's cache folder;
    None when the variable says ``off``."""
    value = os.environ.get(ENVIRONMENT_VARIABLE)
    if value is not None:
        return None if value.strip().lower() in _OFF else Path(value).expanduser()
    import platformdirs

    return Path(platformdirs.user_cache_dir("enginelab", appauthor=False)) / "jax"


def units_cache_dir() -> Path | None:
    """The folder where pint keeps the unit definitions it has parsed (its registry then builds in
    0.02 s instead of 0.3 s): beside the compilation cache, its name with ``-units``; None when the
    cache is off."""
    folder = cache_dir()
    return None if folder is None else folder.with_name(f"{folder.name}-units")


def configure_jax(directory: str | Path | None = None, cache: bool = True) -> None:
    """Switch JAX to float64 and put the compilation cache in ``directory`` (default:
    :func:`cache_dir`), or turn the cache off with ``cache=False``."""
    folder = (Path(directory) if directory is not None else cache_dir()) if cache else None
    settings = {"jax_enable_x64": True, "jax_compilation_cache_dir": None if folder is None else str(folder),
                "jax_persistent_cache_min_compile_time_secs": MIN_COMPILE_TIME_S}
    jax = sys.modules.get("jax")
    for name, value in settings.items():
        if jax is not None:
            jax.config.update(name, value)
        elif value is None:
            os.environ.pop(name.upper(), None)
        else:
            os.environ[name.upper()] = str(value)
