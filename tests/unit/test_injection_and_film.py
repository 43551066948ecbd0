"""Injection time (Kiencke & Nielsen eq. 3.31-3.36) and the x–τ wall film."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from enginelab.physics import fuel_film, injection


def test_fuel_per_injection_is_eq_3_31():
    """4 cylinders at 3000 rpm, 30 g/s air, λ = 1: m_f = ṁ_a/(L_st λ) · 2/(n z) = 20.5 mg."""
    omega = 3000 * np.pi / 30
    m_f = injection.fuel_per_injection_kg(30e-3, omega, 4, 1.0, 14.66)
    assert m_f == pytest.approx(30e-3 / 14.66 * 2 / (50 * 4))
    assert m_f == pytest.approx(20.46e-6, rel=1e-3)


def test_injection_time_scales_with_the_square_root_of_pressure_and_with_lambda_0_over_lambda():
    """eq. 3.32: m_f ∝ t_inj √Δp; eq. 3.35: t_inj = (λ0/λ) t_0 (without dead time)."""
    flow_3bar = injection.injector_flow_kg_s(1.4e-7, 750.0, 3e5)
    assert flow_3bar == pytest.approx(2.96985e-3, rel=1e-5)  # 1.4e-7 m²·√(2·750·3e5 = 4.5e8) = 2.96985e-3 kg/s
    assert float(injection.injector_flow_kg_s(1.4e-7, 750.0, 12e5) / flow_3bar) == pytest.approx(2.0)
    def time_at(lam):
        return injection.injection_time_s(injection.fuel_per_injection_kg(30e-3, 314.16, 4, lam, 14.66), flow_3bar, 0.0)
    assert time_at(1.2) == pytest.approx(time_at(1.0) / 1.2)


def test_dead_time_and_its_compensation_3_36():
    """Δt·U_B is constant: the nominal 1 ms at 14 V, twice that at 7 V, (14/11) ms = 1.27273 ms at 11 V."""
    assert injection.dead_time_s(14.0, 1e-3, 14.0) == pytest.approx(1e-3, rel=1e-15)
    assert injection.dead_time_s(7.0, 1e-3, 14.0) == pytest.approx(2.0 * injection.dead_time_s(14.0, 1e-3, 14.0))
    dead = injection.dead_time_s(11.0, 1e-3, 14.0)
    assert dead == pytest.approx(1.27273e-3, rel=1e-5)
    t = injection.injection_time_s(20e-6, 3e-3, dead)
    assert float(injection.injected_fuel_kg(t, 3e-3, dead)) == pytest.approx(20e-6)
    assert float(injection.injected_fuel_kg(0.5e-3, 3e-3, dead)) == 0.0  # shorter than the dead time


def test_film_step_response_and_steady_state():
    """A step of injection: the cylinder first gets (1 - X) of it, then all of it with time constant τ;
    the film settles at X τ ṁ_inj."""
    x, tau, flow = 0.3, 0.25, 1e-3
    solution = solve_ivp(lambda t, m: [fuel_film.film_mass_rate_kg_s(flow, m[0], x, tau)], (0, 2.0), [0.0],
                         dense_output=True, rtol=1e-10, atol=1e-14)
    for t in (0.0, 0.25, 1.0):
        film = solution.sol(t)[0]
        expected = flow * (1 - x * np.exp(-t / tau))
        assert float(fuel_film.cylinder_fuel_flow_kg_s(flow, film, x, tau)) == pytest.approx(expected, rel=1e-7)
    assert solution.y[0, -1] == pytest.approx(x * tau * flow, rel=1e-3)


def test_compensation_inverts_the_film_model():
    command = fuel_film.compensated_injection_kg_s(1.2e-3, 5e-5, 0.3, 0.25)
    assert float(fuel_film.cylinder_fuel_flow_kg_s(command, 5e-5, 0.3, 0.25)) == pytest.approx(1.2e-3, rel=1e-14)
