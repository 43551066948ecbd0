"""Crossley & Cook (1991) sub-models evaluated at sample points against the published equations."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from enginelab.physics import crossley_cook as cc


# f(8.97°) by hand: 2.821 - 0.469221 + 0.10299·80.4609 - 0.00063·721.7343 = 2.821 - 0.469221 + 8.286668 - 0.454693
@pytest.mark.parametrize("angle_deg, expected_g_s", [(0.0, 2.821), (10.0, 2.821 - 0.5231 + 10.299 - 0.63),
                                                     (8.97, 10.183754)])
def test_crossley_cook_angle_factor(angle_deg, expected_g_s):
    assert float(cc.angle_factor_kg_s(np.radians(angle_deg))) * 1e3 == pytest.approx(expected_g_s)


def test_crossley_cook_pressure_factor_is_continuous_and_signed():
    r = np.array([0.2, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0])
    g = np.asarray(cc.pressure_factor(r * 1e5))
    expected = [1.0, 1.0, 2 * np.sqrt(0.75 - 0.5625), 0.0, -2 * np.sqrt(2 / 3 - 4 / 9), -1.0, -1.0]
    np.testing.assert_allclose(g, expected, atol=1e-12)
    for branch_point in (0.5, 1.0, 2.0):  # continuous where the branches meet
        below, above = np.asarray(cc.pressure_factor(np.array([branch_point - 1e-10,
                                                                              branch_point + 1e-10]) * 1e5))
        assert below == pytest.approx(above, abs=5e-5)


def test_port_flow_at_the_published_initial_state():
    """ṁ_ao(209 rad/s, 0.543 bar) = -0.366 + 0.08979·209·0.543 - 0.0337·209·0.543² + 0.0001·209²·0.543 g/s."""
    n, p = 209.0, 0.543
    expected = -0.366 + 0.08979 * n * p - 0.0337 * n * p ** 2 + 0.0001 * n ** 2 * p
    assert expected == pytest.approx(10.12, abs=0.01)
    assert float(cc.port_flow_kg_s(cc.INITIAL_SPEED_RAD_S, cc.INITIAL_MANIFOLD_PRESSURE_PA)) * 1e3 == pytest.approx(
        expected, rel=1e-12)


def test_manifold_rate_is_0_41328_bar_per_gram():
    assert float(cc.manifold_pressure_rate_pa_s(2e-3, 1e-3)) == pytest.approx(0.41328e5, rel=1e-12)


def test_torque_regression_at_a_sample_point():
    """T(0.2 g, AFR 14.6, σ = 15°, 209 rad/s) term by term: -181.3 + 75.872 + 319.886 - 181.186 + 3.9 - 0.63
    + 5.643 - 4.673867 + 1.5048 + 7.65 - 2.25 = 44.415933 N·m."""
    assert float(cc.torque_nm(0.2e-3, 14.6, np.radians(15.0), 209.0)) == pytest.approx(44.415933, rel=1e-7)


def test_torque_at_the_published_initial_state_is_the_25_nm_load():
    """Steady charge m_a = ṁ_ao π/ω = 10.1192 g/s·π/209 = 0.152107 g (209 rad/s, 0.543 bar), AFR 14.6,
    σ = 15°: T = 24.954 N·m, the 25 N·m load the engine tests run the published initial state with."""
    charge = float(cc.port_flow_kg_s(cc.INITIAL_SPEED_RAD_S, cc.INITIAL_MANIFOLD_PRESSURE_PA)) * np.pi / 209.0
    assert charge * 1e3 == pytest.approx(0.152107, rel=1e-5)
    assert float(cc.torque_nm(charge, 14.6, np.radians(15.0), 209.0)) == pytest.approx(24.954, abs=1e-3)


@pytest.mark.parametrize("m_g, sigma, n", [(0.2, 15.0, 209.0), (0.35, 25.0, 300.0), (0.1, 5.0, 100.0)])
def test_best_torque_mixture_is_afr_12_89_at_every_charge_spark_and_speed(m_g, sigma, n):
    """∂T/∂AFR = 21.91 - 2·0.85 AFR = 0 at AFR = 21.91/1.7 = 12.888 (no cross terms with m, σ, N): the
    torque peaks there, by autodiff and against neighbours."""
    def torque(afr):
        return cc.torque_nm(m_g * 1e-3, afr, np.radians(sigma), n)
    best = 21.91 / 1.7
    assert float(jax.grad(torque)(best)) == pytest.approx(0.0, abs=1e-12)
    assert float(torque(best)) > max(float(torque(best - 0.5)), float(torque(best + 0.5)))


def test_mbt_spark_advance_is_34_degrees_at_0_2_g_and_209_rad_s():
    """∂T/∂σ = 0.26 - 0.0056 σ + 0.00048 N + 2.55 m - 0.1 σ m = 0 gives
    σ* = (0.26 + 0.00048·209 + 2.55·0.2)/(2(0.0028 + 0.05·0.2)) = 0.87032/0.0256 = 33.996875°."""
    def torque(sigma_deg):
        return cc.torque_nm(0.2e-3, 14.6, jnp.radians(sigma_deg), 209.0)
    assert float(jax.grad(torque)(33.996875)) == pytest.approx(0.0, abs=1e-10)
    assert float(torque(33.996875)) > max(float(torque(30.0)), float(torque(38.0)))


def test_torque_rises_with_charge_at_the_nominal_point():
    """At AFR 14.6 and σ = 15°, dT/dm_a = 379.36 + 2.55·15 - 0.05·15² = 406.36 N·m per gram."""
    t1 = float(cc.torque_nm(0.20e-3, 14.6, np.radians(15.0), 209.0))
    t2 = float(cc.torque_nm(0.21e-3, 14.6, np.radians(15.0), 209.0))
    assert (t2 - t1) / 0.01 == pytest.approx(406.36, rel=1e-9)


def test_published_initial_state_is_nearly_balanced_at_9_degrees():
    """At a throttle angle of 8.97° the published initial state (209 rad/s, 0.543 bar) has throttle
    and port flow within 0.5 %: it is (close to) a steady state of the manifold."""
    inflow = float(cc.throttle_flow_kg_s(np.radians(8.97), cc.INITIAL_MANIFOLD_PRESSURE_PA))
    outflow = float(cc.port_flow_kg_s(cc.INITIAL_SPEED_RAD_S, cc.INITIAL_MANIFOLD_PRESSURE_PA))
    assert inflow == pytest.approx(outflow, rel=5e-3)
