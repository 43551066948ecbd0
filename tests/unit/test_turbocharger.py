"""Turbocharger map equations (physics/turbocharger.py)."""

import numpy as np
import pytest

from enginelab.physics import turbocharger as tc


def test_isentropic_head_and_outlet_temperature():
    head = float(tc.isentropic_head_j_kg(2.0, 298.0, 1005.0, 1.4))
    assert head == pytest.approx(1005.0 * 298.0 * (2 ** (0.4 / 1.4) - 1))
    t2 = float(tc.compressor_outlet_temperature_k(2.0, 298.0, 1.4, 0.75))
    assert (t2 - 298.0) * 1005.0 == pytest.approx(head / 0.75)  # P_c = ṁ cp ΔT = ṁ h/η_c


def test_compressor_flow_falls_to_zero_at_the_zero_flow_head_and_scales_with_speed():
    args = (298.0, 1005.0, 1.4, 0.04, 1.0, 0.71, 11250.0)
    omega = 11250.0
    h0 = (omega * 0.04) ** 2 / 2
    ratio_at_h0 = (1 + h0 / (1005.0 * 298.0)) ** (1.4 / 0.4)
    assert float(tc.compressor_flow_kg_s(ratio_at_h0 * 1.01, omega, *args)) < 1e-6
    assert float(tc.compressor_flow_kg_s(1.0, omega, *args)) == pytest.approx(0.71)
    assert float(tc.compressor_flow_kg_s(1.0, omega / 2, *args)) == pytest.approx(0.355)


def test_turbine_power_and_shaft_balance():
    p = float(tc.turbine_power_w(0.4, 800.0, 2.0, 1150.0, 1.35, 0.7))
    assert p == pytest.approx(0.7 * 0.4 * 1150.0 * 800.0 * (1 - 2 ** (-0.35 / 1.35)))
    assert float(tc.turbine_power_w(0.4, 800.0, 1.0, 1150.0, 1.35, 0.7)) == 0.0
    assert float(tc.shaft_speed_rate_rad_s2(5e3, 4e3, 1e4, 5e-4)) == pytest.approx(1e3 / (5e-4 * 1e4))


def test_exhaust_temperature_from_the_fuel_energy():
    t = float(tc.exhaust_temperature_k(330.0, 0.44, 0.021, 42.78e6, 0.35, 1150.0))
    assert t == pytest.approx(330.0 + 0.35 * 0.021 * 42.78e6 / (0.461 * 1150.0))
    assert 700 < t < 1000 and np.isfinite(t)
