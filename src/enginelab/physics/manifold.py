"""Filling and emptying of an intake manifold (mean-value, lumped volume).

Isothermal form: Arifin et al. eq. 13, dp_m/dt = R ϑ_m / V_m (ṁ_in - ṁ_out); with a temperature
that changes by a law of its own (a lag), the term p_m (dϑ_m/dt)/ϑ_m keeps the mass balance.
Adiabatic form: the energy balance of Kiencke & Nielsen eq. 3.42-3.46, d(m u)/dt = Σ ṁ_in h_in -
ṁ_out h_out for an ideal gas with constant cp, cv, solved for the two states p_m and ϑ_m:

    dp_m/dt = κ R / V_m (Σ ṁ_in ϑ_in - ṁ_out ϑ_m)
    dϑ_m/dt = R ϑ_m / (p_m V_m) [Σ ṁ_in (κ ϑ_in - ϑ_m) - (κ - 1) ṁ_out ϑ_m]

Several inflows (throttle air, EGR) are passed as a tuple of flows (with a tuple of their
temperatures); a flow may be an array of any shape (a batch), and nothing is summed over an
array's axis. With EGR the
manifold also carries the mass fraction x of recirculated exhaust (a species balance, the
mean-value form of Kiencke & Nielsen's remark in section 3.1.2 that recirculated exhaust takes the
place of fresh air).
"""

from __future__ import annotations

import jax.numpy as jnp

from .four_stroke import CYCLE_ANGLE_RAD


def _inflows(flows) -> tuple:
    return tuple(flows) if isinstance(flows, (tuple, list)) else (flows,)


def isothermal_pressure_rate_pa_s(inflow_kg_s, outflow_kg_s, temperature_k, volume_m3, gas_constant_j_kgk):
    """dp_m/dt = R ϑ_m / V_m (ṁ_in - ṁ_out) (Arifin eq. 13); ``inflow_kg_s`` one flow or a tuple of flows."""
    return gas_constant_j_kgk * temperature_k / volume_m3 * (sum(_inflows(inflow_kg_s)) - outflow_kg_s)


def pressure_rate_pa_s(inflow_kg_s, outflow_kg_s, pressure_pa, temperature_k, temperature_rate_k_s, volume_m3,
                       gas_constant_j_kgk):
    """dp/dt = R ϑ / V (ṁ_in - ṁ_out) + p (dϑ/dt)/ϑ for a volume whose temperature ϑ is a state of
    its own: the ideal-gas law m = pV/(Rϑ) differentiated at constant V, so that dm/dt = ṁ_in - ṁ_out
    (Arifin eq. 13 is the case dϑ/dt = 0); ``inflow_kg_s`` one flow or a tuple of flows."""
    return (isothermal_pressure_rate_pa_s(inflow_kg_s, outflow_kg_s, temperature_k, volume_m3, gas_constant_j_kgk)
            + pressure_pa * temperature_rate_k_s / temperature_k)


def adiabatic_rates(inflow_kg_s, inflow_temperature_k, outflow_kg_s, pressure_pa, temperature_k, volume_m3,
                    gas_constant_j_kgk, heat_capacity_ratio):
    """(dp_m/dt in Pa/s, dϑ_m/dt in K/s) of the adiabatic manifold (Kiencke & Nielsen eq. 3.42-3.46);
    ``inflow_kg_s`` and ``inflow_temperature_k`` one flow and its temperature, or tuples of them."""
    k, r = heat_capacity_ratio, gas_constant_j_kgk
    inflows = tuple(zip(_inflows(inflow_kg_s), _inflows(inflow_temperature_k), strict=True))
    enthalpy_in = sum(flow * temp for flow, temp in inflows)
    pressure_rate = k * r / volume_m3 * (enthalpy_in - outflow_kg_s * temperature_k)
    temperature_rate = r * temperature_k / (pressure_pa * volume_m3) * (
        sum(flow * (k * temp - temperature_k) for flow, temp in inflows) - (k - 1.0) * outflow_kg_s * temperature_k)
    return pressure_rate, temperature_rate


def filling_time_constant_s(volume_m3, volumetric_eff, displacement_m3, speed_rad_s):
    """τ = V_m / (η_v V_d ω/(4π)) of the linearised isothermal manifold with a speed-density outflow.

    From eq. 13 and 14: dp_m/dt = R ϑ/V_m ṁ_in - η_v V_d ω/(4π V_m) p_m, so small pressure changes
    settle with τ = 4π V_m / (η_v V_d ω) (the issue's V_m/(η_v V_d N/120) with N in rpm).
    """
    return CYCLE_ANGLE_RAD * volume_m3 / (volumetric_eff * displacement_m3 * speed_rad_s)


def egr_fraction_rate(air_inflow_kg_s, egr_inflow_kg_s, egr_frac, manifold_mass_kg):
    """dx/dt = [ṁ_egr (1 - x) - x max(ṁ_air, 0)] / m_m, the EGR mass fraction of a well-mixed
    manifold (from dm_egr/dt = ṁ_egr - x ṁ_out and dm/dt = ṁ_air + ṁ_egr - ṁ_out; gas that flows
    back out through the throttle leaves with the manifold's fraction). At steady state
    x = ṁ_egr/(ṁ_air + ṁ_egr)."""
    return (egr_inflow_kg_s * (1.0 - egr_frac) - egr_frac * jnp.maximum(air_inflow_kg_s, 0.0)) / manifold_mass_kg
