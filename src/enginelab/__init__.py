"""enginelab: physics-based simulation of engines, powertrains and vehicles.

Importing enginelab switches JAX to float64 (``jax_enable_x64``): every model computes in
double precision, on the CPU unless JAX finds an accelerator.
"""

import jax

jax.config.update("jax_enable_x64", True)

__version__ = "0.1.0"
