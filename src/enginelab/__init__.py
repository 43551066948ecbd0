"""enginelab: physics-based simulation of engines, powertrains and vehicles.

Importing enginelab switches JAX to float64 (``jax_enable_x64``): every model computes in
double precision, on the CPU unless JAX finds an accelerator. It also turns on JAX's persistent
compilation cache in the user's cache folder (see :mod:`enginelab.cache`), so that a model compiled
once is not compiled again in the next process. Neither imports JAX: the command line's help and
listings stay fast, and JAX picks both settings up when a model first needs it.
"""

from .cache import configure_jax

configure_jax()

__version__ = "0.1.0"
