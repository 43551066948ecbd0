"""The free-piston gasifier's processes (NRC ME-240, Swiderski, Rueter & Gagné 1973), SI units.

The report writes the diesel cylinder in piston travel x (volume A_d x, zero at the inner
mechanical limit); here it is written in volume, V = A_d x, which is the same. One working gas
(R, γ, c_p = γR/(γ - 1)) serves every chamber, so that the report's closed-form heat releases close
the first law exactly: the heat a process takes is its change of pV/(γ - 1) plus its work.
"""

from __future__ import annotations

import jax.numpy as jnp


def polytropic_pressure_pa(anchor_pressure_pa, anchor_volume_m3, volume_m3, exponent_ratio):
    """p = p_a (V_a / V)^n, a closed chamber's polytropic change from its anchor state (ME-240
    §3.1.2: dp/dt = -n p ẋ / x integrated); n = 0 holds the pressure."""
    return anchor_pressure_pa * (anchor_volume_m3 / volume_m3) ** exponent_ratio


def constant_volume_then_pressure_burn(compression_pressure_pa, idp_volume_m3, heat_j, peak_pressure_pa,
                                       heat_capacity_ratio):
    """Combustion model I at inner dead point (ME-240 eq. 1-4): the heat ``heat_j`` (m_f HV η)
    released at constant volume until the preset peak pressure, the rest at constant pressure.
    Returns (P₆, V₇): the pressure it burns at and the volume at the end of combustion (A_d x_d7).

    Too little heat to reach the peak burns all at constant volume (eq. 3: P₆ = P₅ + (γ-1) Q / V₆);
    a compression pressure P₅ at or above the peak burns all at P₅ (eq. 4)."""
    gamma = heat_capacity_ratio
    constant_volume_pa = compression_pressure_pa + heat_j * (gamma - 1.0) / idp_volume_m3
    burn_pressure_pa = jnp.maximum(compression_pressure_pa, jnp.minimum(constant_volume_pa, peak_pressure_pa))
    heat_left_j = heat_j - idp_volume_m3 * (burn_pressure_pa - compression_pressure_pa) / (gamma - 1.0)
    # eq. 2: the constant-pressure heat is c_p/R · P₆ (V₇ - V₆) = γ/(γ - 1) · P₆ (V₇ - V₆)
    return burn_pressure_pa, idp_volume_m3 + heat_left_j * (gamma - 1.0) / (gamma * burn_pressure_pa)


def polytropic_heat_j(start_pressure_pa, start_volume_m3, volume_m3, heat_capacity_ratio, exponent_ratio):
    """Heat a closed charge takes along p V^n = const from (p₅, V₅) to V (ME-240 eq. 6, combustion
    model II): Q = m c_v T₅ [(V₅/V)^(n-1) - 1] (1 - (γ-1)/(n-1)), with m c_v T₅ = p₅V₅/(γ-1).

    The report prints the last factor's sign as + in one line of its derivation and - in eq. 6; -
    is right (the work done on the gas, m R ΔT/(n-1), is not heat)."""
    gamma, n = heat_capacity_ratio, exponent_ratio
    return (start_pressure_pa * start_volume_m3 / (gamma - 1.0) * ((start_volume_m3 / volume_m3) ** (n - 1.0) - 1.0)
            * (1.0 - (gamma - 1.0) / (n - 1.0)))


def polytropic_heat_volume_m3(start_pressure_pa, start_volume_m3, heat_j, heat_capacity_ratio, exponent_ratio):
    """The volume at which :func:`polytropic_heat_j` has taken ``heat_j``: where model II's fuel
    runs out before inner dead point (a case ME-240 does not treat; the charge is adiabatic after)."""
    gamma, n = heat_capacity_ratio, exponent_ratio
    thermal_j = start_pressure_pa * start_volume_m3 / (gamma - 1.0) * (1.0 - (gamma - 1.0) / (n - 1.0))
    return start_volume_m3 * (1.0 + heat_j / thermal_j) ** (-1.0 / (n - 1.0))


def friction_force_n(speed_m_s, coulomb_n, viscous_n_s_m, regularisation_speed_m_s):
    """F_f = -F_c sgn(ẋ) - c ẋ (ME-240 eq. 9), the sign function regularised as tanh(ẋ / ε) so that
    the motion's Jacobian stays finite at the dead points."""
    return -coulomb_n * jnp.tanh(speed_m_s / regularisation_speed_m_s) - viscous_n_s_m * speed_m_s


def polytropic_temperature_k(start_temperature_k, pressure_ratio, exponent_ratio):
    """T = T₁ (p/p₁)^((n-1)/n) along a polytropic: the compressor's delivery temperature (ME-240
    Table 2's compressor exponents)."""
    return start_temperature_k * pressure_ratio ** ((exponent_ratio - 1.0) / exponent_ratio)


def gas_power_w(mass_flow_kg_s, temperature_k, pressure_pa, ambient_pressure_pa, heat_capacity_ratio,
                gas_constant_j_kgk):
    """Gas horsepower: the power of the gas expanded isentropically from (p, T) to ambient,
    ṁ c_p T [1 - (p_amb/p)^((γ-1)/γ)] (the rating of a gasifier's output gas, ME-240 Table 2)."""
    gamma = heat_capacity_ratio
    heat_capacity_j_kgk = gamma * gas_constant_j_kgk / (gamma - 1.0)
    return mass_flow_kg_s * heat_capacity_j_kgk * temperature_k * (
        1.0 - (ambient_pressure_pa / pressure_pa) ** ((gamma - 1.0) / gamma))
