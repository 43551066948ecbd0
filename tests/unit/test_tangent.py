"""The tangent-linear recurrence of a fixed-step run against JAX's own derivative of the same loop."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from enginelab import presets
from enginelab.core import tangent
from enginelab.core.simulation import Simulation

STEP_S = 0.01


def _step(params, inputs, x, index):
    """One RK4 step of a damped pendulum with a torque input (held after the last step)."""
    torque = inputs["torque"][jnp.minimum(index, inputs["torque"].shape[0] - 1)]

    def rate(x):
        return jnp.stack([x[1], -params["g_over_l"] * jnp.sin(x[0]) - params["damping"] * x[1] * jnp.abs(x[1])
                          + torque])
    k1 = rate(x)
    k2 = rate(x + STEP_S / 2 * k1)
    k3 = rate(x + STEP_S / 2 * k2)
    k4 = rate(x + STEP_S * k3)
    return x + STEP_S / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def _plain(params, inputs, initial, steps):
    final, starts = jax.lax.scan(lambda x, i: (_step(params, inputs, x, i), x), initial, jnp.arange(steps))
    return jnp.concatenate([starts, final[None]])


def _linear(params, inputs, initial, steps):
    return tangent.run_steps(_step, lambda p, u: lambda x, i: _step(p, u, x, i), params, inputs, initial, steps)


@pytest.mark.parametrize("block_steps", [8192, 7, 10])  # one block; 31 steps in 5 blocks of 7 (4 extra); 4 of 8
def test_derivatives_equal_those_of_the_plain_loop(monkeypatch, block_steps):
    monkeypatch.setattr(tangent, "BLOCK_STEPS", block_steps)
    steps = 31
    params = {"g_over_l": jnp.asarray(9.81), "damping": jnp.asarray(0.3)}
    inputs = {"torque": jnp.sin(jnp.arange(steps) * 0.4)}
    initial = jnp.array([1.2, -0.5])

    def final(run):
        return lambda p, u, x0: run(p, u, x0, steps)[-1] @ jnp.array([1.0, 0.3])
    np.testing.assert_array_equal(_linear(params, inputs, initial, steps), _plain(params, inputs, initial, steps))
    ours = jax.grad(final(_linear), argnums=(0, 1, 2))(params, inputs, initial)
    theirs = jax.grad(final(_plain), argnums=(0, 1, 2))(params, inputs, initial)
    for mine, reference in zip(jax.tree.leaves(ours), jax.tree.leaves(theirs)):
        np.testing.assert_allclose(mine, reference, rtol=1e-12, atol=1e-14)
    tangents = ({"g_over_l": 1.0, "damping": -2.0}, {"torque": jnp.ones(steps)}, jnp.array([0.1, 0.2]))
    history = lambda run: lambda p, u, x0: run(p, u, x0, steps)  # noqa: E731
    _, ours = jax.jvp(history(_linear), (params, inputs, initial), tangents)
    _, theirs = jax.jvp(history(_plain), (params, inputs, initial), tangents)
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-14)


def test_a_run_in_blocks_has_the_gradient_of_a_run_in_one(monkeypatch):
    """idle-4 over 0.5 s: the gradient of its final speed with the steps in one block and in blocks
    of 64 (reverse mode recomputing each block) agree to rounding."""
    engine = presets.load("idle-4")

    def gradient():
        simulation = Simulation(engine.system, 1e-3, 0.5, record=[])

        def speed(inertia):
            params = {**engine.params, "crankshaft": engine.params["crankshaft"].replace(inertia_kg_m2=inertia)}
            return simulation.solve(params, engine.operating_point)["crankshaft.speed_rad_s"][-1]
        return jax.grad(speed)(engine.params["crankshaft"].inertia_kg_m2)
    whole = gradient()
    monkeypatch.setattr(tangent, "BLOCK_STEPS", 64)
    assert whole != 0.0
    np.testing.assert_allclose(gradient(), whole, rtol=1e-10)
