"""Mean-value turbocharger: compressor, turbine, shaft and exhaust temperature.

A simple, smooth map model of the kind used for control (Luo et al. model the DEUTZ
BF6M1015CP's turbocharger with GT-Suite maps, which are not published; these equations give its
qualitative behaviour, not its numbers):

* compressor: isentropic head h = cp ϑ1 (Π^((κ-1)/κ) - 1); the wheel (tip speed U = ω r) can
  raise at most h0 = ψ U²/2 at zero flow, and the flow falls from ṁ_max(ω) = ṁ_ref ω/ω_ref to
  zero as h approaches h0: ṁ = ṁ_max √(1 - h/h0); outlet ϑ2 = ϑ1 (1 + (Π^((κ-1)/κ) - 1)/η_c);
  power P_c = ṁ cp (ϑ2 - ϑ1);
* turbine: an orifice (Arifin eq. 8-11) from the exhaust manifold to ambient, with power
  P_t = η_t ṁ cp,ex ϑ_ex (1 - Π_t^(-(κ_ex-1)/κ_ex)), Π_t = p_ex/p_amb;
* intercooler: ϑ_out = ϑ_in - ε (ϑ_in - ϑ_coolant), effectiveness ε;
* shaft: J dω/dt = (P_t - P_c)/ω (Luo et al.: the rotor inertia sets the turbo lag);
* exhaust temperature: ϑ_ex = ϑ_im + f_ex m_f H_l / ((m_a + m_f) cp,ex), the share f_ex of the
  fuel energy that leaves as exhaust enthalpy.
"""

from __future__ import annotations

import jax.numpy as jnp


def isentropic_head_j_kg(pressure_ratio, inlet_temperature_k, cp_j_kgk, heat_capacity_ratio):
    """h = cp ϑ1 (Π^((κ-1)/κ) - 1), the specific work of an isentropic compression by Π."""
    return cp_j_kgk * inlet_temperature_k * (pressure_ratio ** ((heat_capacity_ratio - 1.0) / heat_capacity_ratio)
                                             - 1.0)


def compressor_flow_kg_s(pressure_ratio, shaft_speed_rad_s, inlet_temperature_k, cp_j_kgk, heat_capacity_ratio,
                         wheel_radius_m, head_coefficient_ratio, reference_flow_kg_s, reference_speed_rad_s):
    """ṁ = ṁ_ref (ω/ω_ref) √(1 - h/h0), h0 = ψ (ω r)²/2; zero where the wheel cannot reach Π."""
    head = isentropic_head_j_kg(pressure_ratio, inlet_temperature_k, cp_j_kgk, heat_capacity_ratio)
    max_head = head_coefficient_ratio * (shaft_speed_rad_s * wheel_radius_m) ** 2 / 2.0
    margin = jnp.clip(1.0 - head / jnp.maximum(max_head, 1e-9), 1e-12, None)
    return reference_flow_kg_s * shaft_speed_rad_s / reference_speed_rad_s * jnp.sqrt(margin)


def compressor_outlet_temperature_k(pressure_ratio, inlet_temperature_k, heat_capacity_ratio, compressor_eff):
    """ϑ2 = ϑ1 (1 + (Π^((κ-1)/κ) - 1)/η_c)."""
    rise = pressure_ratio ** ((heat_capacity_ratio - 1.0) / heat_capacity_ratio) - 1.0
    return inlet_temperature_k * (1.0 + rise / compressor_eff)


def intercooler_outlet_temperature_k(inlet_temperature_k, coolant_temperature_k, effectiveness_eff):
    """ϑ_out = ϑ_in - ε (ϑ_in - ϑ_coolant): a heat exchanger of effectiveness ε (the share of the
    largest possible temperature drop it achieves; Incropera & DeWitt, ch. 11)."""
    return inlet_temperature_k - effectiveness_eff * (inlet_temperature_k - coolant_temperature_k)


def turbine_power_w(mass_flow_kg_s, inlet_temperature_k, expansion_ratio, cp_j_kgk, heat_capacity_ratio,
                    turbine_eff):
    """P_t = η_t ṁ cp ϑ_ex (1 - Π_t^(-(κ-1)/κ))."""
    return turbine_eff * mass_flow_kg_s * cp_j_kgk * inlet_temperature_k * (
        1.0 - expansion_ratio ** ((1.0 - heat_capacity_ratio) / heat_capacity_ratio))


def shaft_speed_rate_rad_s2(turbine_power_w, compressor_power_w, shaft_speed_rad_s, inertia_kg_m2,
                            minimum_speed_rad_s=100.0):
    """J dω/dt = (P_t - P_c)/ω; ω is floored for the division so that the shaft can start from rest."""
    return (turbine_power_w - compressor_power_w) / (inertia_kg_m2 * jnp.maximum(shaft_speed_rad_s,
                                                                                  minimum_speed_rad_s))


def exhaust_temperature_k(intake_temperature_k, air_flow_kg_s, fuel_flow_kg_s, lower_heating_value_j_kg,
                          exhaust_energy_frac, cp_exhaust_j_kgk):
    """ϑ_ex = ϑ_im + f_ex ṁ_f H_l / ((ṁ_a + ṁ_f) cp,ex)."""
    return intake_temperature_k + exhaust_energy_frac * fuel_flow_kg_s * lower_heating_value_j_kg / (
        (air_flow_kg_s + fuel_flow_kg_s) * cp_exhaust_j_kgk)
