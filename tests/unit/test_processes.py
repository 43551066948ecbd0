"""State changes of section 2.1.3: closed forms, the first law, exact cp(T) integration."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, simpson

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


def test_isothermal_heat_is_the_temperature_times_the_entropy_change():
    """Reversible at constant ϑ: q = ϑ ΔS, ΔS from the entropy polynomials s(ϑ, p) (not from the work formula).
    p1V1 = 1e5·5e-4 = 50 J, so q = 50 J · ln 2 = 34.65736 J."""
    p = pr.isothermal(AIR, START, 1.0e-3)
    assert float(p.heat_j) == pytest.approx(300.0 * float(p.entropy_change_j_k), rel=1e-12)
    assert float(p.heat_j) == pytest.approx(34.65736, rel=1e-6)


def test_polytropic_heat_at_constant_kappa_is_the_polytropic_specific_heat_times_dt():
    """q = m cv (n - κ)/(n - 1) Δϑ (polytropic specific heat). For n = 1.3, 5e-4 → 1e-4 m³:
    m cv = p1V1/(ϑ1(κ - 1)) = 50/(300·0.4) = 0.416667 J/K, ϑ2 = 300·5^0.3 = 486.197 K,
    (n - κ)/(n - 1) = -1/3, so q = 0.416667·(-1/3)·186.197 = -25.8607 J."""
    p = pr.polytropic(AIR_STANDARD, START, 1.3, 1e-4)
    assert float(p.end.temperature_k) == pytest.approx(486.197, rel=1e-6)
    assert float(p.heat_j) == pytest.approx(-25.8607, rel=1e-5)


def test_isentropic_work_is_the_integral_of_p_dv_along_the_path():
    """w = ∫p dV by Simpson's rule over 4001 states of the cp(T) isentropic path, independent of
    the w = -Δu the process reports."""
    p = pr.isentropic(AIR, START, 5e-5)
    line = pr.path(AIR, "isentropic", START, p.end, 4001)
    work = simpson(np.asarray(line.pressure_pa), x=np.asarray(line.volume_m3))
    assert float(p.work_j) == pytest.approx(work, rel=1e-11)
    assert float(p.work_j) == pytest.approx(-186.91863, rel=1e-7)


def test_temperature_dependent_isobaric_heat_is_the_exact_integral_of_cp():
    """q = m ∫cp dϑ (eq. 2.32) with cp(T), 300 → 1500 K, and w = m R Δϑ (eq. 2.35, from pV = mRT)."""
    p = pr.isobaric(AIR, START, 1500.0)
    m = float(pr.state_mass_kg(AIR, START))
    integral, _ = quad(lambda t: float(g.cp_j_kgk(AIR, t)), 300.0, 1500.0, points=[1000.0], epsabs=0, epsrel=1e-13)
    # exact up to the 1e-10-level mismatch of the NASA low/high fits where they meet at 1000 K
    assert float(p.heat_j) == pytest.approx(m * integral, rel=1e-9)
    assert float(p.work_j) == pytest.approx(m * float(AIR.gas_constant_j_kgk) * 1200.0, rel=1e-12)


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


_CP = jax.jit(g.cp_j_kgk)
_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(32)


def _gauss_nodes(a, b):
    """Nodes and weights of 32-point Gauss-Legendre on [a, b]: exact to rounding for the quartic cp
    of one NASA range, and for 1/ϑ or V^-n over the ratios (≤ 3) used here."""
    return 0.5 * (b - a) * _GAUSS_NODES + 0.5 * (a + b), 0.5 * (b - a) * _GAUSS_WEIGHTS


def _caloric_integrals(gas, t1, t2):
    """∫cp dϑ, ∫cv dϑ, ∫cp/ϑ dϑ and ∫cv/ϑ dϑ from ϑ1 to ϑ2 by quadrature of cp(ϑ), split where the
    NASA fits meet."""
    edges = [t1, gas.t_mid_k, t2] if min(t1, t2) < gas.t_mid_k < max(t1, t2) else [t1, t2]
    totals = np.zeros(4)
    for a, b in zip(edges[:-1], edges[1:]):
        t, w = _gauss_nodes(a, b)
        cp = np.asarray(_CP(gas, t))
        cv = cp - float(gas.gas_constant_j_kgk)
        totals += [w @ cp, w @ cv, w @ (cp / t), w @ (cv / t)]
    return totals


def _fit_jumps(gas):
    """|Δh/R| and |Δs°/R| between the NASA low and high fits where they meet (t_mid), read off the
    property functions just below and at t_mid: the fits' own disagreement, used only as a tolerance."""
    below, at = np.nextafter(gas.t_mid_k, 0.0), gas.t_mid_k
    r = float(gas.gas_constant_j_kgk)
    jump_h = abs(float(g.enthalpy_j_kg(gas, at) - g.enthalpy_j_kg(gas, below))) / r
    jump_s = abs(float(g.entropy_j_kgk(gas, at, 1e5) - g.entropy_j_kgk(gas, below, 1e5))) / r
    return jump_h, jump_s


def _work_by_quadrature(gas, name, process, exponent):
    """∫p dV along the process: Simpson over the states of ``processes.path`` for the four named
    paths, Gauss over p = p1 (V1/V)^n for the polytropic one."""
    start, end = process.start, process.end
    if name == "polytropic":
        p1, v1 = float(start.pressure_pa), float(start.volume_m3)
        v, w = _gauss_nodes(v1, float(end.volume_m3))
        return float(w @ (p1 * (v1 / v) ** exponent))
    line = pr.path(gas, name, start, end, 2001)
    return float(simpson(np.asarray(line.pressure_pa), x=np.asarray(line.volume_m3)))


@settings(max_examples=150, deadline=None)
@given(gas_is_air=st.booleans(), p1=st.floats(2e4, 5e6), v1=st.floats(1e-5, 1e-2), t1=st.floats(420.0, 900.0),
       ratio=st.floats(0.5, 3.0), exponent=st.floats(1.05, 1.6))
def test_every_process_obeys_the_first_law_with_work_and_energies_by_quadrature(gas_is_air, p1, v1, t1, ratio,
                                                                                exponent):
    """For every process, independently of the closed forms and of q = Δu + w inside the code:
    w = ∫p dV along the path, q = m ∫cv dϑ + ∫p dV (first law), Δh = m ∫cp dϑ, and
    ΔS = m (∫cv/ϑ dϑ + R ln(V2/V1)) (Gibbs, ds = cv dϑ/ϑ + R dv/v); the end state keeps the mass.

    The quadratures are exact to ~1e-13 pV. A process that crosses 1000 K also carries the jump
    of the NASA low and high fits of air there (Δh/R = 1.8e-6 K, Δs°/R = 6.2e-9), which the
    tolerance adds: m R (Δh/R + 1000 K·Δs°/R) for energies, m R Δs°/R for entropy."""
    gas = AIR if gas_is_air else AIR_STANDARD
    r = float(gas.gas_constant_j_kgk)
    for name, p in _all_processes(gas_is_air, p1, v1, t1, ratio, exponent).items():
        scale = float(p1 * v1)
        m0, m1 = float(pr.state_mass_kg(gas, p.start)), float(pr.state_mass_kg(gas, p.end))
        assert m1 == pytest.approx(m0, rel=1e-12), name  # closed system
        ta, tb = float(p.start.temperature_k), float(p.end.temperature_k)
        cp_dt, cv_dt, cp_over_t, cv_over_t = _caloric_integrals(gas, ta, tb)
        work = _work_by_quadrature(gas, name, p, exponent)
        crosses = min(ta, tb) < gas.t_mid_k < max(ta, tb)
        jump_h, jump_s = _fit_jumps(gas) if crosses else (0.0, 0.0)
        tol = 1e-12 * scale + m0 * r * (jump_h + gas.t_mid_k * jump_s)
        tol_s = 1e-12 * scale / t1 + m0 * r * jump_s
        assert float(p.work_j) == pytest.approx(work, abs=tol), name
        assert float(p.heat_j) == pytest.approx(m0 * cv_dt + work, abs=tol), name  # q = Δu + w
        assert float(p.enthalpy_change_j) == pytest.approx(m0 * cp_dt, abs=tol), name
        entropy = m0 * (cv_over_t + r * np.log(float(p.end.volume_m3) / float(p.start.volume_m3)))
        assert float(p.entropy_change_j_k) == pytest.approx(entropy, abs=tol_s), name
        if name == "isobaric":
            assert entropy == pytest.approx(m0 * cp_over_t, abs=tol_s)  # ds = cp dϑ/ϑ at constant p
        if name == "isothermal":
            assert float(p.heat_j) == pytest.approx(t1 * float(p.entropy_change_j_k), abs=1e-12 * scale)  # q = ϑ ΔS
        if name == "isentropic":
            assert abs(float(p.entropy_change_j_k)) < 1e-12 * scale / t1
            assert work == pytest.approx(-m0 * cv_dt, abs=tol)  # adiabatic: the work is the loss of u
