"""Heat transfer from the cylinder gas to its walls: Woschni's correlation.

Woschni (1967, SAE 670931) in the form and units of Heywood (1988) eq. 12.19:

    h = 3.26 B^-0.2 p^0.8 T^-0.55 w^0.8      [W/(m²·K); B in m, p in kPa, T in K, w in m/s]
    w = C_1 S̄_p + C_2 (V_d T_r / (p_r V_r)) (p - p_m)

with the characteristic gas velocity w from the mean piston speed and, during combustion, the
pressure rise over the motored pressure p_m (the same cylinder without combustion, from the
reference state r, usually inlet valve closing). Heywood's constants: C_1 = 6.18 during gas
exchange and 2.28 during compression, combustion and expansion; C_2 = 0 during gas exchange and
compression and 3.24e-3 m/(s·K) during combustion and expansion.

The motored pressure is the model's own motored compression: the charge at the reference state
compressed isentropically with its temperature-dependent properties (what the closed, adiabatic
cylinder does unfired; the walls' heat, a few per cent of the pressure at TDC, left out). In
closed form (:func:`motored_state`, a Newton solve of ds = 0), or as a rate
(:func:`motored_temperature_rate_k_rad`) whose temperature a model integrates with its other
states, p_m then following from the gas law (:func:`motored_pressure_pa`).
"""

from __future__ import annotations

import jax.numpy as jnp

from . import gas
from .gas import IdealGas

#: the coefficient of Heywood eq. 12.19, W/(m²·K) with B in m, p in kPa, T in K, w in m/s
WOSCHNI_COEFFICIENT = 3.26
#: the exponent of the gas temperature in Heywood eq. 12.19
WOSCHNI_TEMPERATURE_EXPONENT = -0.55
#: C_1 during gas exchange (valves open)
WOSCHNI_C1_GAS_EXCHANGE = 6.18
#: C_1 with the valves closed (compression, combustion, expansion)
WOSCHNI_C1_CLOSED = 2.28
#: C_2 during combustion and expansion, m/(s·K) (0 during gas exchange and compression)
WOSCHNI_C2_COMBUSTION = 3.24e-3


def woschni_velocity_m_s(mean_piston_speed_m_s, pressure_pa, motored_pressure_pa, displaced_volume_m3,
                         reference_temperature_k, reference_pressure_pa, reference_volume_m3, c1, c2):
    """Woschni's characteristic gas velocity w = C_1 S̄_p + C_2 V_d T_r/(p_r V_r) (p - p_m), m/s
    (Heywood 1988 eq. 12.19)."""
    combustion = c2 * displaced_volume_m3 * reference_temperature_k / (reference_pressure_pa * reference_volume_m3)
    return c1 * mean_piston_speed_m_s + combustion * (pressure_pa - motored_pressure_pa)


def woschni_coefficient_w_m2k(bore_m, pressure_pa, temperature_k, velocity_m_s):
    """Woschni's heat-transfer coefficient h = 3.26 B^-0.2 p^0.8 T^-0.55 w^0.8 (p in kPa), W/(m²·K)
    (Heywood 1988 eq. 12.19); a negative velocity (a motored pressure above the actual one) counts
    as none."""
    return (WOSCHNI_COEFFICIENT * bore_m ** -0.2 * (pressure_pa / 1000.0) ** 0.8
            * temperature_k ** WOSCHNI_TEMPERATURE_EXPONENT * jnp.maximum(velocity_m_s, 0.0) ** 0.8)


def motored_state(volume_m3, reference_pressure_pa, reference_volume_m3, reference_temperature_k, charge: IdealGas):
    """(p_m, T_m): the pressure and temperature of ``charge`` compressed (or expanded) isentropically
    from the reference state to ``volume_m3``, ds = 0 with its c_v(T) (Kiencke & Nielsen eq. 2.10,
    :func:`~enginelab.physics.gas.isentropic_temperature_for_volume_k`) and p = p_r (V_r/V)(T/T_r)
    (eq. 2.1, the mass held)."""
    temperature = gas.isentropic_temperature_for_volume_k(charge, reference_temperature_k,
                                                          volume_m3 / reference_volume_m3)
    return (reference_pressure_pa * reference_volume_m3 / volume_m3 * temperature / reference_temperature_k,
            temperature)


def motored_temperature_rate_k_rad(temperature_k, volume_m3, volume_slope_m3_rad, heat_capacity_ratio):
    """dT_m/dα = -(κ(T_m) - 1) T_m (dV/dα)/V: the isentrope ds = 0 (Kiencke & Nielsen eq. 2.10,
    c_v dT/T = -R dV/V, with R/c_v = κ - 1) as a rate, so that the motored temperature T_m can be
    carried as a state and integrated with the cylinder: one κ(T_m) per evaluation, where
    :func:`motored_state` solves for it by Newton's method."""
    return -(heat_capacity_ratio - 1.0) * temperature_k * volume_slope_m3_rad / volume_m3


def motored_temperature_at_volume_k(temperature_k, volume_m3, target_volume_m3, heat_capacity_ratio_of):
    """The motored temperature T_m carried on from ``volume_m3`` to the near ``target_volume_m3``
    along the isentrope, d ln T/d ln V = 1 - κ(T) (eq. 2.10), by one trapezoidal (Heun) step in ln V
    without iteration (``heat_capacity_ratio_of``: T -> κ(T)): exact for a constant κ, and with
    κ(T) in error by a term of order (Δ ln V)³ (air, a 3 % change of volume as over 1° before TDC:
    3e-8 relative)."""
    log_ratio = jnp.log(target_volume_m3 / volume_m3)
    first = 1.0 - heat_capacity_ratio_of(temperature_k)
    guess = temperature_k * jnp.exp(first * log_ratio)
    return temperature_k * jnp.exp(0.5 * (first + 1.0 - heat_capacity_ratio_of(guess)) * log_ratio)


def motored_pressure_pa(temperature_k, volume_m3, reference_pressure_pa, reference_volume_m3,
                        reference_temperature_k):
    """p_m = p_r (V_r/V)(T_m/T_r): the reference state's mass at the motored temperature T_m (eq. 2.1)."""
    return reference_pressure_pa * reference_volume_m3 / volume_m3 * temperature_k / reference_temperature_k


def chamber_surface_m2(bore_m, travel_m, clearance_volume_m3):
    """The surface the gas wets in a flat-topped cylinder: head and piston crown, 2 π B²/4, and the
    liner over the clearance height V_c/(π B²/4) plus the piston travel."""
    area = jnp.pi * bore_m ** 2 / 4.0
    return 2.0 * area + jnp.pi * bore_m * (clearance_volume_m3 / area + travel_m)


def wall_heat_flow_w(coefficient_w_m2k, surface_m2, gas_temperature_k, wall_temperature_k):
    """Q̇_w = h A (T - T_w), positive from the gas to the wall (Newton's law of cooling)."""
    return coefficient_w_m2k * surface_m2 * (gas_temperature_k - wall_temperature_k)
