"""Woschni's wall heat transfer: the chamber's surface, the gas velocity's combustion term, the
direction of the heat flow and the size of the coefficient."""

import math

import pytest
from scipy.integrate import solve_ivp

from enginelab.physics import gas, kinematics
from enginelab.physics import heat_transfer as h


def test_the_chamber_surface_is_head_crown_and_the_wetted_liner():
    bore, clearance = 0.086, 5.55e-5
    area = math.pi * bore ** 2 / 4
    assert float(h.chamber_surface_m2(bore, 0.0, clearance)) == pytest.approx(2 * area + 4 * clearance / bore,
                                                                                 rel=1e-14)
    # a cylinder (flat ends) of height H has the surface 2A + π B H
    assert float(h.chamber_surface_m2(bore, 0.086, clearance)) == pytest.approx(
        2 * area + math.pi * bore * (clearance / area + 0.086), rel=1e-14)


def test_the_combustion_term_of_the_gas_velocity_vanishes_on_the_motored_pressure():
    args = (8.0, 30e5, 30e5, 5e-4, 350.0, 1e5, 5e-4, h.WOSCHNI_C1_CLOSED, h.WOSCHNI_C2_COMBUSTION)
    assert float(h.woschni_velocity_m_s(*args)) == pytest.approx(2.28 * 8.0)
    fired = float(h.woschni_velocity_m_s(8.0, 60e5, *args[2:]))
    assert fired > 2.28 * 8.0  # combustion stirs the gas


def test_the_motored_state_of_a_constant_property_gas_is_its_isentrope():
    """With constant κ the isentrope is p V^κ = const and T V^(κ-1) = const (Kiencke & Nielsen eq. 2.58)."""
    kappa = 1.35
    pressure, temperature = h.motored_state(1e-4, 1e5, 5e-4, 350.0, gas.constant_property_gas(kappa))
    assert float(pressure) == pytest.approx(1e5 * 5 ** kappa, rel=1e-12)
    assert float(temperature) == pytest.approx(350.0 * 5 ** (kappa - 1.0), rel=1e-12)


def test_the_motored_state_of_air_has_the_entropy_it_started_with():
    """Air's κ falls as it heats: compressed fivefold from 350 K, its motored pressure lies below
    the isentrope of its starting κ, and its entropy is the start's (ds = 0, eq. 2.10)."""
    air = gas.air()
    pressure, temperature = h.motored_state(1e-4, 1e5, 5e-4, 350.0, air)
    assert float(gas.entropy_j_kgk(air, temperature, pressure)) == pytest.approx(
        float(gas.entropy_j_kgk(air, 350.0, 1e5)), abs=1e-9)
    assert float(pressure) < 1e5 * 5 ** float(gas.heat_capacity_ratio(air, 350.0))


def test_the_motored_temperature_rate_integrated_is_the_closed_form_isentrope():
    """dT_m/dα = -(κ(T_m) - 1) T_m V'/V (eq. 2.10 as a rate), integrated in ln V by solve_ivp at
    rtol 1e-12 over a fivefold compression of air from 350 K, ends at the closed form's temperature
    (Newton on ds = 0)."""
    air = gas.air()
    _, expected = h.motored_state(1e-4, 1e5, 5e-4, 350.0, air)

    def rate(log_volume, temperature):  # V'/V per unit of ln V is 1
        return [float(h.motored_temperature_rate_k_rad(temperature[0], 1.0, 1.0,
                                                       gas.heat_capacity_ratio(air, temperature[0])))]
    solution = solve_ivp(rate, (math.log(5e-4), math.log(1e-4)), [350.0], method="DOP853", rtol=1e-12, atol=1e-12)
    assert solution.y[0, -1] == pytest.approx(float(expected), rel=1e-10)


def test_the_motored_temperature_carried_to_a_near_volume_is_the_isentropes():
    """The trapezoidal step along the isentrope: exact for a constant κ (T V^(κ-1) = const, eq.
    2.58), and for air within 1e-7 of the closed form over a step of about 1 °CA before TDC (a 3 %
    change of volume; measured 3.4e-8, the step's error of order (Δ ln V)³), but only within 1 %
    over the whole fivefold compression (measured 0.56 %): a step, not a solve."""
    kappa = 1.35
    carried = h.motored_temperature_at_volume_k(600.0, 1e-4, 0.5e-4, lambda t: kappa)
    assert float(carried) == pytest.approx(600.0 * 2.0 ** (kappa - 1.0), rel=1e-14)
    air = gas.air()
    _, start = h.motored_state(1.03e-4, 1e5, 5e-4, 350.0, air)
    _, end = h.motored_state(1e-4, 1e5, 5e-4, 350.0, air)
    step = h.motored_temperature_at_volume_k(start, 1.03e-4, 1e-4, lambda t: gas.heat_capacity_ratio(air, t))
    assert float(step) == pytest.approx(float(end), rel=1e-7)
    whole = h.motored_temperature_at_volume_k(350.0, 5e-4, 1e-4, lambda t: gas.heat_capacity_ratio(air, t))
    assert float(whole) == pytest.approx(float(end), rel=1e-2)
    # a step, not a solve: its error is there, of third order, eight times larger for a step
    # twice as long (a solve would leave round-off; a one-sided step, second order, four times)
    def error(start_volume):
        _, begin = h.motored_state(start_volume, 1e5, 5e-4, 350.0, air)
        step = h.motored_temperature_at_volume_k(begin, start_volume, 1e-4, lambda t: gas.heat_capacity_ratio(air, t))
        return abs(float(step) / float(end) - 1.0)
    assert error(1.03 ** 2 * 1e-4) / error(1.03e-4) == pytest.approx(8.0, rel=0.1)
    assert error(1.03e-4) > 1e-9


def test_the_motored_pressure_is_the_reference_mass_at_the_motored_temperature():
    """p_m = p_r (V_r/V)(T_m/T_r) (eq. 2.1 at the reference state's mass)."""
    assert float(h.motored_pressure_pa(700.0, 1e-4, 1e5, 5e-4, 350.0)) == pytest.approx(1e5 * 5.0 * 2.0, rel=1e-14)


def test_heat_flows_from_the_hotter_side_and_not_without_gas_motion():
    coefficient = h.woschni_coefficient_w_m2k(0.086, 40e5, 2000.0, 20.0)
    assert float(h.wall_heat_flow_w(coefficient, 0.01, 2000.0, 450.0)) > 0
    assert float(h.wall_heat_flow_w(coefficient, 0.01, 350.0, 450.0)) < 0
    assert float(h.woschni_coefficient_w_m2k(0.086, 40e5, 2000.0, 0.0)) == 0.0
    assert float(h.woschni_coefficient_w_m2k(0.086, 40e5, 2000.0, -5.0)) == 0.0


def test_the_coefficient_near_firing_tdc_is_of_the_published_order():
    """Near peak pressure of a car engine Woschni's h is of the order of kW/(m²·K) (Heywood 1988,
    ch. 12); a unit slip (p in Pa or bar instead of kPa) would move it by a factor of 40 or more."""
    speed = kinematics.mean_piston_speed_m_s(0.086, 2000 * math.pi / 30)
    coefficient = float(h.woschni_coefficient_w_m2k(0.086, 50e5, 2200.0, 2.28 * speed + 10.0))
    assert 500.0 < coefficient < 4000.0


def test_the_coefficient_at_unit_state_is_heywoods_constant():
    """Heywood (1988) eq. 12.19, h = 3.26 B^-0.2 p^0.8 T^-0.55 w^0.8 with p in kPa: at B = 1 m,
    p = 1 kPa, T = 1 K and w = 1 m/s it is its constant, 3.26 W/(m²·K)."""
    assert float(h.woschni_coefficient_w_m2k(1.0, 1000.0, 1.0, 1.0)) == pytest.approx(3.26, rel=1e-14)


@pytest.mark.parametrize("argument, power", [(0, -0.2), (1, 0.8), (2, -0.55), (3, 0.8)])
def test_the_coefficient_scales_with_heywoods_powers(argument, power):
    """Doubling the bore, pressure, temperature or velocity multiplies h by 2 to the power of
    Heywood's eq. 12.19 (Woschni 1967): -0.2, 0.8, -0.55, 0.8."""
    state = [0.086, 40e5, 1500.0, 15.0]
    doubled = list(state)
    doubled[argument] *= 2.0
    ratio = float(h.woschni_coefficient_w_m2k(*doubled) / h.woschni_coefficient_w_m2k(*state))
    assert ratio == pytest.approx(2.0 ** power, rel=1e-12)
