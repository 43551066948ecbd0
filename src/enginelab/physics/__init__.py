"""Level 1: pure functions on jax.numpy, SI units, no state. One topic per module."""
