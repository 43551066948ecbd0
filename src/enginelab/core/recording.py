"""What a Simulation records: every recorded signal at every recorded point, from the history of
the carried vector, in one [points, signals] buffer."""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .stepping import Stepping

#: recorded points whose outputs are evaluated together (vectorised) after the run
OUTPUT_BATCH = 4096


def table(stepping: Stepping, params, history):
    """The recorded signals at the points of ``history`` ([points, vector]): the history itself
    when only the states are recorded; otherwise the outputs evaluated vectorised over
    :data:`OUTPUT_BATCH` points at a time (the last batch overlapping the one before), so that the
    intermediate arrays stay small however long the run: its memory is its history and the table."""
    simulation, system = stepping.simulation, stepping.system
    recorded, decimation, dt = simulation._recorded, simulation._decimation, simulation.step_s
    if recorded.names == simulation._carried.names:
        return history

    def row(xs):
        point, vector = xs
        index = point * decimation
        states = simulation._carried.unpack(vector)
        t = stepping.time_of((stepping.first + index) * dt, states)
        return recorded.pack({**states, **system.output(t, states, stepping.inputs_at(index), params)},
                             stepping.batch)
    points = history.shape[0]
    if points <= OUTPUT_BATCH:
        return jax.vmap(row)((jnp.arange(points), history))

    def fill(batch, rows_so_far):
        start = jnp.minimum(batch * OUTPUT_BATCH, points - OUTPUT_BATCH)
        rows = jax.vmap(row)((start + jnp.arange(OUTPUT_BATCH), jax.lax.dynamic_slice_in_dim(history, start,
                                                                                             OUTPUT_BATCH)))
        return jax.lax.dynamic_update_slice_in_dim(rows_so_far, rows, start, axis=0)
    empty = jnp.zeros((points, recorded.size, *history.shape[2:]))
    return jax.lax.fori_loop(0, -(-points // OUTPUT_BATCH), fill, empty)
