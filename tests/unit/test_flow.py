"""Throttle area and compressible orifice flow (Arifin et al. eq. 1-11; Crossley & Cook 1991)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import quad

from enginelab.physics import flow

GAMMA = 1.4


def _numerical_open_area(angle, bore, shaft, closed_angle, n=2001):
    """Bore disk minus the projected plate (ellipse) and shaft (strip), counted on a fine grid."""
    r = bore / 2
    x, y = np.meshgrid(np.linspace(-r, r, n), np.linspace(-r, r, n))
    c = np.cos(angle) / np.cos(closed_angle)
    inside = x ** 2 + y ** 2 <= r ** 2
    plate = x ** 2 / r ** 2 + y ** 2 / (r * c) ** 2 <= 1.0
    shaft_strip = np.abs(y) <= shaft / 2
    return np.count_nonzero(inside & ~plate & ~shaft_strip) * (2 * r / (n - 1)) ** 2


@pytest.mark.parametrize("angle_deg", [10.0, 20.0, 35.0, 60.0, 80.0, 88.0])
def test_throttle_area_matches_the_geometry(angle_deg):
    bore, shaft, closed = 0.06, 0.008, np.radians(7.0)
    exact = float(flow.throttle_open_area_m2(np.radians(angle_deg), bore, shaft, closed))
    assert exact == pytest.approx(_numerical_open_area(np.radians(angle_deg), bore, shaft, closed), rel=4e-3, abs=2e-6)


def test_throttle_area_is_zero_closed_and_maximal_open():
    bore, shaft, closed = 0.06, 0.008, np.radians(7.0)
    assert float(flow.throttle_open_area_m2(closed, bore, shaft, closed)) == pytest.approx(0.0, abs=1e-15)
    radius = bore / 2  # fully open: the bore minus the shaft's strip |y| ≤ d/2, whose area is ∫2√(R² - y²) dy
    strip, _ = quad(lambda y: 2.0 * np.sqrt(radius ** 2 - y ** 2), -shaft / 2, shaft / 2, epsabs=0, epsrel=1e-13)
    full = np.pi * radius ** 2 - strip
    assert float(flow.throttle_open_area_m2(np.pi / 2, bore, shaft, closed)) == pytest.approx(full, rel=1e-12)
    angles = jnp.radians(jnp.linspace(7.0, 90.0, 200))
    areas = np.asarray(flow.throttle_open_area_m2(angles, bore, shaft, closed))
    assert np.all(np.diff(areas) >= -1e-15)


def test_throttle_area_gradient_is_finite_everywhere():
    grad = jax.vmap(jax.grad(lambda t: flow.throttle_open_area_m2(t, 0.06, 0.008, np.radians(7.0))))
    slopes = np.asarray(grad(jnp.radians(jnp.linspace(7.0, 90.0, 500))))
    assert np.all(np.isfinite(slopes)) and np.all(slopes >= -1e-12)


def test_choked_flow_function_is_the_limit_of_eq_4():
    """Ψ* = 0.6847 for γ = 1.4; Arifin's printed eq. 6 {γ(2γ/(γ-1))^((γ+1)/(γ-1))}^½ gives 405.8, not a limit."""
    critical = float(flow.critical_pressure_ratio(GAMMA))
    assert critical == pytest.approx(0.5283, abs=1e-4)
    psi_star = float(flow.choked_flow_function(GAMMA))
    assert psi_star == pytest.approx(0.6847, abs=1e-4)
    assert float(flow._isentropic_flow_function(critical, GAMMA)) == pytest.approx(psi_star, rel=1e-12)
    printed_eq_6 = np.sqrt(GAMMA * (2 * GAMMA / (GAMMA - 1)) ** ((GAMMA + 1) / (GAMMA - 1)))
    assert printed_eq_6 == pytest.approx(405.8, abs=0.05)


def test_flow_function_is_continuous_and_peaks_at_the_choke_point():
    ratios = jnp.linspace(0.0, 1.0, 20001)
    psi = np.asarray(flow.flow_function(ratios, GAMMA))
    assert np.max(np.abs(np.diff(psi))) < 2e-3  # no jumps on a 5e-5 grid
    assert psi[-1] == 0.0 and np.all(psi <= float(flow.choked_flow_function(GAMMA)) + 1e-15)
    critical = float(flow.critical_pressure_ratio(GAMMA))
    assert np.all(psi[np.asarray(ratios) < critical] == pytest.approx(float(flow.choked_flow_function(GAMMA))))


def test_flow_function_slope_is_finite_at_pressure_ratio_one():
    slope = jax.grad(lambda r: flow.flow_function(r, GAMMA))
    for r in (0.3, 0.6, 0.989, 0.991, 0.999999, 1.0):
        assert np.isfinite(float(slope(r)))


def test_laminar_branch_joins_eq_4_smoothly_and_is_linear_at_one():
    """C¹ at the switch Π_l = 0.99 (eq. 4's slope there is -6.96; a straight line to Ψ(1) = 0 would
    have -14.1), Ψ(1) = 0 with no curvature (laminar: flow ∝ pressure difference), and Ψ falling
    monotonically towards Π = 1."""
    def psi(r):
        return flow.flow_function(r, GAMMA)
    slope, curvature = jax.grad(psi), jax.grad(jax.grad(psi))
    below, above = 0.99 - 1e-9, 0.99 + 1e-9
    assert float(psi(above)) == pytest.approx(float(psi(below)), rel=1e-7)
    assert float(slope(below)) == pytest.approx(-6.96, abs=0.005)
    assert float(slope(above)) == pytest.approx(float(slope(below)), rel=1e-6)
    assert float(psi(1.0)) == 0.0 and abs(float(curvature(1.0))) < 1e-9
    assert float(slope(1.0)) == pytest.approx(float(psi(1.0 - 1e-8)) / -1e-8, rel=1e-6)  # the full slope at 1
    ratios = jnp.linspace(0.98, 1.0, 2001)
    assert np.all(np.diff(np.asarray(psi(ratios))) < 0.0)
    assert np.all(np.asarray(jax.vmap(slope)(ratios)) < 0.0)


def test_mass_flow_is_heywood_orifice_equation_and_reverses():
    area, cd, p0, t0, r = 5e-4, 0.8, 1.0e5, 298.0, 287.05
    choked = float(flow.orifice_mass_flow_kg_s(area, cd, p0, t0, 0.3e5, 320.0, r, GAMMA))
    assert choked == pytest.approx(cd * area * p0 / np.sqrt(r * t0) * 0.68473, rel=1e-4)  # eq. 11
    forward = float(flow.orifice_mass_flow_kg_s(area, cd, p0, t0, 0.8e5, 320.0, r, GAMMA))
    backward = float(flow.orifice_mass_flow_kg_s(area, cd, 0.8e5, 320.0, p0, t0, r, GAMMA))
    assert backward == pytest.approx(-forward, rel=1e-14)
    assert float(flow.orifice_mass_flow_kg_s(area, cd, p0, t0, p0, t0, r, GAMMA)) == 0.0


def test_mass_flow_derivative_is_continuous_through_pressure_ratio_one():
    """Reverse flow near p_m = p_0: the flow and its slope change smoothly through zero."""
    def mass_flow(p_manifold):
        return flow.orifice_mass_flow_kg_s(5e-4, 0.8, 1.0e5, 298.0, p_manifold, 298.0, 287.05, GAMMA)
    slopes = [float(jax.grad(mass_flow)(p)) for p in (0.9999e5, 1.0e5, 1.0001e5)]
    assert all(np.isfinite(slopes)) and all(s < 0 for s in slopes)
    assert slopes[0] == pytest.approx(slopes[2], rel=0.02)
