"""The Magic Formula's closed-form peak and slip stiffness, and the slip's relaxation."""

import jax
import numpy as np
import pytest

from enginelab.physics import tyre

NORMAL_N = 5000.0


def test_the_force_peaks_at_d_times_the_load_where_c_arctan_reaches_a_right_angle():
    """With E = 0, F = D N sin(C arctan(B κ)) peaks at D N where C arctan(B κ) = π/2."""
    b, c, d = 10.0, 1.9, 0.8
    slip = np.linspace(0.0, 1.0, 200001)
    force = np.asarray(tyre.magic_formula_force_n(slip, NORMAL_N, b, c, d, 0.0))
    assert force.max() == pytest.approx(d * NORMAL_N, rel=1e-9)
    assert slip[np.argmax(force)] == pytest.approx(np.tan(np.pi / (2 * c)) / b, abs=1e-5)
    assert force[-1] < 0.95 * force.max()  # beyond the peak the tyre spins and gives less


def test_the_slip_stiffness_at_zero_slip_is_b_c_d_times_the_load_and_the_force_is_odd():
    b, c, d, e = 10.0, 1.9, 1.0, 0.97
    stiffness = jax.grad(tyre.magic_formula_force_n)(0.0, NORMAL_N, b, c, d, e)
    assert stiffness == pytest.approx(b * c * d * NORMAL_N, rel=1e-12)
    braking, driving = (float(tyre.magic_formula_force_n(slip, NORMAL_N, b, c, d, e)) for slip in (-0.05, 0.05))
    assert braking == pytest.approx(-driving, rel=1e-12) and driving > 0.0  # braking mirrors driving


def test_the_slip_relaxes_to_the_kinematic_slip_over_the_relaxation_length():
    """At constant speeds, dκ/dt = (ω r - v - v κ)/σ gives κ(t) = κ_ss (1 - exp(-v t / σ)), κ_ss = (ω r - v)/v."""
    speed, radius, wheel, length = 10.0, 0.3, 35.0, 0.5
    steps, dt = 2000, 1e-4

    def step(kappa, _):
        return kappa + dt * tyre.slip_rate_per_s(wheel, radius, speed, kappa, length), None
    kappa, _ = jax.lax.scan(step, 0.0, None, length=steps)  # Euler, its error O(dt)
    steady = (wheel * radius - speed) / speed
    assert kappa == pytest.approx(steady * (1 - np.exp(-speed * steps * dt / length)), rel=2e-3)
