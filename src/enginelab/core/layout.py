"""Named values packed into one vector: the form in which a Simulation carries its states from step
to step and records its signals (one vector a step fuses into a few kernels; many separate signals
cost a kernel each)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import jax
import jax.numpy as jnp
import numpy as np


class Layout:
    """Named values of declared shapes (scalars by default) packed into one vector along its first
    axis; a batch occupies the axes after the value's own."""

    def __init__(self, names: tuple[str, ...], shapes: Mapping[str, tuple[int, ...]]):
        self.names, self.shapes = names, {n: tuple(shapes.get(n, ())) for n in names}
        sizes = [math.prod(self.shapes[n]) for n in names]
        self.offsets = dict(zip(names, np.cumsum([0, *sizes[:-1]]).tolist()))
        self.sizes, self.size = dict(zip(names, sizes)), sum(sizes)

    def pack(self, values: Mapping[str, object], batch: tuple[int, ...]) -> jax.Array:
        """One vector [entries, *batch] of the values, each broadcast to its shape and the batch."""
        if not self.names:
            return jnp.zeros((0, *batch))
        parts = []
        for name in self.names:
            value, shape = jnp.asarray(values[name], dtype=float), self.shapes[name]
            extra = value.shape[len(shape):]  # the batch axes come after the value's own shape
            value = jnp.broadcast_to(value.reshape(*shape, *(1,) * (len(batch) - len(extra)), *extra), (*shape, *batch))
            parts.append(value.reshape(self.sizes[name], *batch))
        return jnp.concatenate(parts)

    def unpack(self, vector) -> dict:
        return {n: (vector[self.offsets[n]] if not self.shapes[n] else
                    vector[self.offsets[n]:self.offsets[n] + self.sizes[n]].reshape(*self.shapes[n], *vector.shape[1:]))
                for n in self.names}

    def batch_shape(self, values: Mapping[str, object]) -> tuple[int, ...]:
        """The batch axes of these values (what follows each value's declared shape)."""
        return jnp.broadcast_shapes(*(jnp.shape(values[n])[len(self.shapes[n]):] for n in self.names))
