"""Turbocharger map equations (physics/turbocharger.py)."""

import pytest

from enginelab.physics import gas as g
from enginelab.physics import turbocharger as tc


def test_isentropic_head_and_outlet_temperature():
    """The isentropic end temperature from gas.py's Newton solution of ds = 0 (not Π^((κ-1)/κ)):
    head = cp (ϑ2s - ϑ1) = 65 592 J/kg for Π = 2 from 298 K; ϑ2 = 298 (1 + 0.219013/0.75) = 385.0214 K."""
    air = g.constant_property_gas(1.4, 1005.0 * 0.4 / 1.4)  # cp = 1005 J/(kg·K)
    t2s = float(g.isentropic_temperature_for_pressure_k(air, 298.0, 2.0))
    head = float(tc.isentropic_head_j_kg(2.0, 298.0, 1005.0, 1.4))
    assert head == pytest.approx(1005.0 * (t2s - 298.0), rel=1e-12)
    assert head == pytest.approx(65592.4, rel=1e-6)
    t2 = float(tc.compressor_outlet_temperature_k(2.0, 298.0, 1.4, 0.75))
    assert t2 == pytest.approx(298.0 + (t2s - 298.0) / 0.75, rel=1e-12)  # ϑ2 - ϑ1 = (ϑ2s - ϑ1)/η_c
    assert t2 == pytest.approx(385.0214, rel=1e-6)


def test_compressor_flow_falls_to_zero_at_the_zero_flow_head_and_scales_with_speed():
    args = (298.0, 1005.0, 1.4, 0.04, 1.0, 0.71, 11250.0)
    omega = 11250.0
    h0 = (omega * 0.04) ** 2 / 2
    ratio_at_h0 = (1 + h0 / (1005.0 * 298.0)) ** (1.4 / 0.4)
    assert float(tc.compressor_flow_kg_s(ratio_at_h0 * 1.01, omega, *args)) < 1e-6
    assert float(tc.compressor_flow_kg_s(1.0, omega, *args)) == pytest.approx(0.71)
    assert float(tc.compressor_flow_kg_s(1.0, omega / 2, *args)) == pytest.approx(0.355)


def test_turbine_power_and_shaft_balance():
    """Isentropic expansion 800 K, Π_t = 2 (κ 1.35, cp 1150) by gas.py's Newton solution:
    P_t = η_t ṁ cp (ϑ_ex - ϑ_out,s) = 0.7·0.4·1150·(800 - ϑ_out,s) = 42 371 W. Shaft:
    dω/dt = (P_t - P_c)/(J ω) = (5000 - 4000)/(5e-4·1e4) = 200 rad/s²."""
    exhaust = g.constant_property_gas(1.35, 1150.0 * 0.35 / 1.35)
    t_out = float(g.isentropic_temperature_for_pressure_k(exhaust, 800.0, 0.5))
    p = float(tc.turbine_power_w(0.4, 800.0, 2.0, 1150.0, 1.35, 0.7))
    assert p == pytest.approx(0.7 * 0.4 * 1150.0 * (800.0 - t_out), rel=1e-12)
    assert p == pytest.approx(42370.87, rel=1e-6)
    assert float(tc.turbine_power_w(0.4, 800.0, 1.0, 1150.0, 1.35, 0.7)) == 0.0
    assert float(tc.shaft_speed_rate_rad_s2(5e3, 4e3, 1e4, 5e-4)) == pytest.approx(200.0, rel=1e-12)


def test_exhaust_temperature_from_the_fuel_energy():
    """Energy balance: ϑ_ex = 330 + 0.35·0.021·42.78e6/((0.44 + 0.021)·1150) = 330 + 314 433/530.15
    = 923.102 K."""
    t = float(tc.exhaust_temperature_k(330.0, 0.44, 0.021, 42.78e6, 0.35, 1150.0))
    assert t == pytest.approx(923.102, rel=1e-6)
