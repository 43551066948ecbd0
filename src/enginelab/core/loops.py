"""The time loop of a Simulation's compiled run: its steps in chunks between recorded points, the
history of the carried vector at those points.

Four forms of one loop: with events and fixed steps, blocks of chunks run with plain steps and run
again with steps that locate an event where one was crossed; traced without events, the
tangent-linear recurrence of :mod:`enginelab.core.tangent` (grad and jacfwd 3-5 times cheaper);
traced otherwise, the history as the scan's output (reverse mode through a carried history would
move its cotangent through every step: grad 2.5 times dearer); concrete, each chunk's end written
into the history in place (a concatenation would copy it)."""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .integrators import METHODS
from .stepping import Stepping
from .tangent import run_steps

#: the most states whose fixed-step run is differentiated by its tangent-linear recurrence
#: (:mod:`enginelab.core.tangent`, an n×n Jacobian a step); a larger one by JAX's own rule, one
#: tangent a direction. The mean-value engines (4-10 states) gain 3-5× by the recurrence; the
#: crank-angle cylinder (15) compiles its derivatives 2-4× longer by it (jvp of its IMEP over two
#: cycles: 47 s against 13 s; grad 34 s against 24 s) for runs 1.4-2.8× shorter
TANGENT_MAX_STATES = 12


def history(stepping: Stepping, params, initial, chunks: int, traced: bool):
    """The carried vector at the start and at the end of each of ``chunks`` chunks (of the
    simulation's recording decimation in steps), [chunks + 1, vector]. The chunks run in whole
    blocks; the last one's steps beyond the end run with the last inputs held and are not kept."""
    simulation = stepping.simulation
    events, fixed = stepping.system.events, simulation.method in METHODS
    decimation, size = simulation._decimation, simulation._block_chunks
    step = stepping.function(params, initial, located=False, differentiated=traced)
    total = -(-chunks // size) * size
    per_chunk = jnp.arange(total * decimation).reshape(total, decimation)  # the step indices of each chunk
    if events and fixed:
        final, kept = jax.lax.scan(_block(step, stepping.function(params, initial, located=True,
                                                                  differentiated=traced)),
                                   initial, per_chunk.reshape(-1, size, decimation))
        return jnp.concatenate([kept.reshape(-1, *kept.shape[2:]), final[None]])[:chunks + 1]
    if traced and fixed and not stepping.batch and stepping.count <= TANGENT_MAX_STATES:
        def loop_step(p, u):  # the prepared step of the loop, which JAX does not differentiate
            function = stepping.function(p, initial, located=False, differentiated=False, given=u)
            return lambda x, i: function(x, i)[0]
        states = run_steps(lambda p, u, x, i: stepping.step(p, u, x, i, False)[0], loop_step, params,
                           stepping.inputs, initial, chunks * decimation)
        return states[::decimation]
    if traced:
        def chunk(carry, steps):
            vector, crossed = carry
            end, flags = jax.lax.scan(step, vector, steps)
            return (end, crossed | jnp.any(flags)), vector
        (final, _), kept = jax.lax.scan(chunk, (initial, False), per_chunk)
        return jnp.concatenate([kept, final[None]])

    def record(carry, xs):
        kept, vector = carry
        point, steps = xs
        end = jax.lax.scan(step, vector, steps)[0]
        return (jax.lax.dynamic_update_index_in_dim(kept, end, point + 1, 0), end), None
    empty = jnp.zeros((chunks + 1, *initial.shape)).at[0].set(initial)
    return jax.lax.scan(record, (empty, initial), (jnp.arange(chunks), per_chunk))[0][0]


def _block(step, step_locating):
    """A block of chunks run fast, with plain steps; if an event was crossed in them they are run
    again from the first chunk where one was, each chunk where one is crossed with steps that locate
    it. (A step that could locate an event costs several plain ones, so this is paid only where
    events happen.) Gives (the vector at the block's end, the vector at each chunk's start)."""
    def located_chunk(vector, steps):
        end, flags = jax.lax.scan(step, vector, steps)
        return jax.lax.cond(jnp.any(flags), lambda: jax.lax.scan(step_locating, vector, steps)[0], lambda: end), vector

    def block(vector, xs):
        def plain(v, steps):
            end, flags = jax.lax.scan(step, v, steps)
            return end, (v, jnp.any(flags))
        end, (starts, crossed) = jax.lax.scan(plain, vector, xs)
        first = jnp.argmax(crossed)

        def again(v, numbered):  # the chunks before the first crossing as they were run
            index, steps = numbered
            return jax.lax.cond(index < first, lambda: (starts[jnp.minimum(index + 1, len(xs) - 1)], v),
                                lambda: located_chunk(v, steps))
        return jax.lax.cond(jnp.any(crossed), lambda: jax.lax.scan(again, vector, (jnp.arange(len(xs)), xs)),
                            lambda: (end, starts))
    return block
