"""Derivatives of a fixed-step run by its tangent-linear recurrence, the step's Jacobians evaluated
for all steps at once.

A run is the map x_{k+1} = F(x_k, k; p, u) iterated. Its tangent is the linear recurrence

    δx_{k+1} = J_k δx_k + f_k,    J_k = ∂F/∂x (x_k),    f_k = ∂F/∂p δp + ∂F/∂u δu,

and reverse mode transposes it into the discrete adjoint λ_k = J_kᵀ λ_{k+1} + (the cotangent of
x_k), with the gradient Σ_k (∂F/∂p)ᵀ λ_{k+1}. JAX's own rule differentiates F inside the loop, one
step after another; for a small model on a CPU each step's tangent is then tens of tiny kernels
(idle-4's RK4 step: 51, against 6 for the step itself), and their launches are the run time. Here
the loop runs plain; afterwards J_k and f_k are evaluated for every step at once (``jax.vmap`` over
the steps, where XLA vectorises), and what is left in a loop is one n×n product a step. The result
is the exact derivative of the discrete run, as JAX's rule gives it, to rounding.

Long runs go in blocks, each block's tangent built from its own steps, so that the Jacobians held
at once (and reverse mode's residuals, recomputed block by block) stay within a block."""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp

#: the most steps whose Jacobians are evaluated (and, in reverse mode, held) at once
BLOCK_STEPS = 8192


def _block(step, loop_step):
    """The run of ``step(params, inputs, x, index) -> x`` over one block of step indices, as
    ``(final state, the state at the start of each step)``, with the tangent rule above; the loop
    runs ``loop_step(params, inputs)``, the same step prepared for it."""

    @jax.custom_jvp
    def march(params, inputs, initial, indices):
        function = loop_step(params, inputs)
        return jax.lax.scan(lambda x, index: (function(x, index), x), initial, indices)

    @march.defjvp
    def march_tangent(primals, tangents):
        params, inputs, initial, indices = primals
        d_params, d_inputs, d_initial, _ = tangents
        final, starts = march(params, inputs, initial, indices)
        jacobians = jax.vmap(jax.jacfwd(lambda x, index: step(params, inputs, x, index)))(starts, indices)
        forcing = jax.vmap(lambda x, index: jax.jvp(lambda p, u: step(p, u, x, index), (params, inputs),
                                                    (d_params, d_inputs))[1])(starts, indices)

        def recurrence(d_x, xs):
            jacobian, force = xs
            return jacobian @ d_x + force, d_x
        d_final, d_starts = jax.lax.scan(recurrence, d_initial, (jacobians, forcing))
        return (final, starts), (d_final, d_starts)
    return march


def run_steps(step, loop_step, params, inputs, initial, steps: int):
    """The states at the start of steps 0, 1, …, ``steps`` (the last: the final state) of
    ``step(params, inputs, x, index) -> x`` from ``initial``, a vector, differentiable in
    ``params``, ``inputs`` and ``initial`` by the tangent-linear recurrence. ``loop_step(params,
    inputs)`` returns the step as the loop runs it (``x, index -> x``, prepared). Beyond ``steps`` the
    last block's extra steps (fewer than the blocks) run with index ≥ ``steps``; ``step`` must
    accept them."""
    blocks = math.ceil(steps / BLOCK_STEPS)
    size = math.ceil(steps / blocks)
    march = _block(step, loop_step)
    indices = jnp.arange(blocks * size).reshape(blocks, size)
    if blocks == 1:
        final, starts = march(params, inputs, initial, indices[0])
    else:  # reverse mode recomputes each block's run from its saved start
        block = jax.checkpoint(lambda x, block_indices: march(params, inputs, x, block_indices), prevent_cse=False)
        final, starts = jax.lax.scan(block, initial, indices)
        starts = starts.reshape(-1, *initial.shape)
    return jnp.concatenate([starts, final[None]])[:steps + 1]
