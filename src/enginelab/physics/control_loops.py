"""Elements of a control loop: an actuator with a lag, travel limits and a rate limit, a linear
controller in state space with anti-windup, and its sampled (zero-order-hold) form.

Actuator: the position y follows the command u clipped to its travel, as a first-order lag of
time constant τ whose speed is limited, y' = clip((clip(u, y_min, y_max) - y)/τ, -r, r). An
electronic throttle's position loop behaves so (Kiencke & Nielsen section 3.2.2 on the electronic
throttle; Åström & Murray, Feedback Systems, 2nd ed. 2021, section 11.3 on actuator saturation).

Controller: x' = A x + B e + L w, u = u_0 + C x + D e, with e the control error and w the
actuator's limitation, the limited position less the position an unlimited actuator would reach.
In the loop's linear range w = 0 and the controller is exactly (A, B, C, D); while a limit holds,
the observer-form anti-windup gain L keeps its states from winding up, with A - L C stable
(Åström & Murray section 11.3; for a PI controller L is the back-calculation gain 1/T_t).

Sampled form: over a sample period T with the inputs held, x[k+1] = A_d x[k] + B_d v[k] with
exp([[A, B], [0, 0]] T) = [[A_d, B_d], [0, I]] (the zero-order-hold equivalent; Franklin, Powell
& Workman, Digital Control of Dynamic Systems, 3rd ed. 1998, section 6.3.2).
"""

from __future__ import annotations

import jax.numpy as jnp
import jax.scipy.linalg


def limited_lag_rate(position, command, time_constant_s, low, high, max_rate):
    """y' = clip((clip(u, y_min, y_max) - y)/τ, -r, r) of an actuator with travel and rate limits."""
    return jnp.clip((jnp.clip(command, low, high) - position) / time_constant_s, -max_rate, max_rate)


def linear_combination(a, b, x, v):
    """A x + B v (a state's rate, or its next sample), v the vector of inputs; each of them may
    carry a batch as a last axis."""
    return jnp.einsum("ij...,j...->i...", a, x) + jnp.einsum("ij...,j...->i...", b, v)


def zero_order_hold(a, b, period_s):
    """(A_d, B_d) of x' = A x + B v sampled every ``period_s`` with v held (Franklin et al. 6.3.2);
    A and B may carry a batch as a last axis."""
    n, m = b.shape[:2]
    block = jnp.concatenate([jnp.concatenate([a, b], axis=1), jnp.zeros((m, n + m) + a.shape[2:])], axis=0)
    exponential = jnp.vectorize(jax.scipy.linalg.expm, signature="(k,k)->(k,k)")
    held = jnp.moveaxis(exponential(jnp.moveaxis(block * period_s, (0, 1), (-2, -1))), (-2, -1), (0, 1))
    return held[:n, :n], held[:n, n:]
