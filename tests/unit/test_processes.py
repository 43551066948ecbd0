"""State changes of section 2.1.3: closed forms, the first law, exact cp(T) integration."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from enginelab.physics import gas as g
from enginelab.physics import processes as pr

AIR_STANDARD = g.constant_property_gas(1.4, 287.05)
AIR = g.air()
START = pr.GasState(jnp.asarray(1.0e5), jnp.asarray(5.0e-4), jnp.asarray(300.0))


def _mass(state):
    return float(pr.state_mass_kg(AIR_STANDARD, state))


def test_isothermal_work_is_m_r_t_ln_v_ratio():
    p = pr.isothermal(AIR_STANDARD, START, 1.0e-3)
    expected = _mass(START) * 287.05 * 300.0 * np.log(2.0)
    assert float(p.work_j) == pytest.approx(expected, rel=1e-13)
    assert float(p.heat_j) == pytest.approx(expected, rel=1e-13)
    assert float(p.end.pressure_pa) == pytest.approx(0.5e5)  # eq. 2.29
    assert abs(float(p.internal_energy_change_j)) < 1e-12 and abs(float(p.enthalpy_change_j)) < 1e-12


def test_isobaric_heat_is_m_cp_dt_and_work_m_r_dt():
    p = pr.isobaric(AIR_STANDARD, START, 600.0)
    m, cp = _mass(START), 1.4 * 287.05 / 0.4
    assert float(p.heat_j) == pytest.approx(m * cp * 300.0, rel=1e-13)  # eq. 2.32
    assert float(p.work_j) == pytest.approx(m * 287.05 * 300.0, rel=1e-13)  # eq. 2.35
    assert float(p.end.volume_m3) == pytest.approx(1.0e-3)  # eq. 2.31
    assert float(p.work_j / p.heat_j) == pytest.approx(0.4 / 1.4)  # "0.29 for air"


def test_isochoric_heat_is_m_cv_dt():
    p = pr.isochoric(AIR_STANDARD, START, 900.0)
    assert float(p.work_j) == 0.0
    assert float(p.heat_j) == pytest.approx(_mass(START) * 287.05 / 0.4 * 600.0, rel=1e-13)  # eq. 2.38
    assert float(p.end.pressure_pa) == pytest.approx(3.0e5)  # eq. 2.36


def test_isentropic_follows_p_v_kappa_and_work_m_cv_dt():
    p = pr.isentropic(AIR_STANDARD, START, 5.0e-5)
    assert float(p.end.temperature_k) == pytest.approx(300.0 * 10.0 ** 0.4, rel=1e-13)  # eq. 2.58
    assert float(p.end.pressure_pa * 5e-5 ** 1.4) == pytest.approx(1e5 * 5e-4 ** 1.4, rel=1e-12)  # eq. 2.44
    assert float(p.work_j) == pytest.approx(_mass(START) * 287.05 / 0.4 * (300.0 - float(p.end.temperature_k)),
                                            rel=1e-13)  # eq. 2.47
    assert float(p.heat_j) == pytest.approx(0.0, abs=1e-12)


def test_isentropic_to_pressure_and_to_temperature_agree_with_to_volume():
    by_volume = pr.isentropic(AIR, START, 6.0e-5)
    by_pressure = pr.isentropic_to_pressure(AIR, START, by_volume.end.pressure_pa)
    by_temperature = pr.isentropic_to_temperature(AIR, START, by_volume.end.temperature_k)
    for other in (by_pressure, by_temperature):
        for attr in ("pressure_pa", "volume_m3", "temperature_k"):
            assert float(getattr(other.end, attr)) == pytest.approx(float(getattr(by_volume.end, attr)), rel=1e-11)


def test_polytropic_limits_are_isentropic_and_isothermal():
    poly = pr.polytropic(AIR_STANDARD, START, 1.4, 1e-4)
    isen = pr.isentropic(AIR_STANDARD, START, 1e-4)
    assert float(poly.work_j) == pytest.approx(float(isen.work_j), rel=1e-12)
    assert float(poly.heat_j) == pytest.approx(0.0, abs=1e-10)
    iso = pr.polytropic(AIR_STANDARD, START, 1.0, 1e-4)
    assert float(iso.work_j) == pytest.approx(float(pr.isothermal(AIR_STANDARD, START, 1e-4).work_j), rel=1e-12)


def test_polytropic_with_n_below_kappa_rejects_heat_on_compression():
    p = pr.polytropic(AIR_STANDARD, START, 1.32, 1e-4)
    assert float(p.heat_j) < 0.0 and float(p.work_j) < 0.0
    assert float(p.end.temperature_k) < float(pr.isentropic(AIR_STANDARD, START, 1e-4).end.temperature_k)


def test_temperature_dependent_isochoric_heat_is_the_exact_integral_of_cv():
    p = pr.isochoric(AIR, START, 2500.0)
    integral, _ = quad(lambda t: float(g.cv_j_kgk(AIR, t)), 300.0, 2500.0, points=[1000.0], epsabs=0, epsrel=1e-13)
    # exact up to the 1e-10-level mismatch of the NASA low/high fits where they meet at 1000 K
    assert float(p.heat_j) == pytest.approx(float(pr.state_mass_kg(AIR, START)) * integral, rel=1e-9)


def test_temperature_dependent_isentropic_satisfies_integral_cv_over_t():
    p = pr.isentropic(AIR, START, 4e-5)
    t2 = float(p.end.temperature_k)
    integral, _ = quad(lambda t: float(g.cv_j_kgk(AIR, t)) / t, 300.0, t2, points=[1000.0] if t2 > 1000 else None,
                       epsabs=0, epsrel=1e-13)
    assert integral == pytest.approx(-float(AIR.gas_constant_j_kgk) * np.log(4e-5 / 5e-4), rel=1e-11)
    # cp rises with T, so κ falls and the end temperature is below the constant-κ value
    assert t2 < 300.0 * (5e-4 / 4e-5) ** 0.4


def test_isentropic_jacobian_by_autodiff_matches_finite_differences():
    f = jax.jit(lambda v: pr.isentropic(AIR, START, v).end.temperature_k)
    ad = float(jax.grad(f)(1e-4))
    h = 1e-9
    fd = (float(f(1e-4 + h)) - float(f(1e-4 - h))) / (2 * h)
    assert ad == pytest.approx(fd, rel=1e-6)


@jax.jit
def _all_processes(gas_is_air, p1, v1, t1, ratio, exponent):
    start = pr.GasState(p1, v1, t1)
    gas_out = {}
    for name, gas in (("standard", AIR_STANDARD), ("air", AIR)):
        gas_out[name] = {
            "isothermal": pr.isothermal(gas, start, v1 * ratio),
            "isobaric": pr.isobaric(gas, start, t1 * ratio),
            "isochoric": pr.isochoric(gas, start, t1 * ratio),
            "isentropic": pr.isentropic(gas, start, v1 * ratio),
            "polytropic": pr.polytropic(gas, start, exponent, v1 * ratio),
        }
    return jax.lax.cond(gas_is_air, lambda: gas_out["air"], lambda: gas_out["standard"])


@settings(max_examples=150, deadline=None)
@given(gas_is_air=st.booleans(), p1=st.floats(2e4, 5e6), v1=st.floats(1e-5, 1e-2), t1=st.floats(420.0, 900.0),
       ratio=st.floats(0.5, 3.0), exponent=st.floats(1.05, 1.6))
def test_first_law_and_ideal_gas_law_hold_for_every_process(gas_is_air, p1, v1, t1, ratio, exponent):
    gas = AIR if gas_is_air else AIR_STANDARD
    for name, p in _all_processes(gas_is_air, p1, v1, t1, ratio, exponent).items():
        scale = float(p1 * v1)
        assert float(p.heat_j - p.internal_energy_change_j - p.work_j) == pytest.approx(0.0, abs=1e-12 * scale)
        m0, m1 = pr.state_mass_kg(gas, p.start), pr.state_mass_kg(gas, p.end)
        assert float(m1) == pytest.approx(float(m0), rel=1e-12), name  # closed system
        # dh = du + d(pV) (eq. 2.9)
        d_pv = float(p.end.pressure_pa * p.end.volume_m3 - p.start.pressure_pa * p.start.volume_m3)
        dh_minus_du = float(p.enthalpy_change_j - p.internal_energy_change_j)
        assert dh_minus_du == pytest.approx(d_pv, rel=1e-9, abs=1e-12 * scale)
        if name == "isentropic":
            assert abs(float(p.entropy_change_j_k)) < 1e-12 * scale / t1
        if name in ("isothermal", "isobaric", "isochoric"):
            # reversible heat at constant T, or ∫ dq/T: entropy rises exactly when heat comes in
            heat = float(p.heat_j)
            assert np.sign(float(p.entropy_change_j_k)) == np.sign(heat) or abs(heat) < 1e-9 * scale
