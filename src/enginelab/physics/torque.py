"""Engine torque from fuel energy, friction and pumping (mean-value, four-stroke).

Indicated torque from the fuel burnt per cycle, T_i = η_i m_f H_l / (4π) — Arifin et al. eq. 85
in its fuel-mass form, with one cycle every two revolutions (eq. 95-98: mep = 4π T / V_d). The
efficiency is a peak value times factors for λ, spark timing and speed,
η_i = η_peak η_λ η_σ η_ω, each a parabola 1 - (deviation/width)² that is 1 at the best point and
reaches 0 at ``width`` from it (Guzzella & Onder 2010, ch. 2 on torque generation, model the spark influence so;
the λ factor follows the shape of Kiencke & Nielsen Figure 3.4).
Losses as mean effective pressures: friction by the Barnes-Moss correlation for SI engines
(Heywood 1988, ch. 13: fmep = 0.97 + 0.15 N' + 0.05 N'² bar, N' = N/1000 rpm) and pumping
pmep = p_exhaust - p_intake; brake torque T_b = T_i - (fmep + pmep) V_d / (4π).
"""

from __future__ import annotations

import jax.numpy as jnp


def indicated_torque_nm(fuel_per_cycle_kg, lower_heating_value_j_kg, indicated_eff):
    """T_i = η_i m_f H_l / (4π), fuel per engine cycle (all cylinders)."""
    return indicated_eff * fuel_per_cycle_kg * lower_heating_value_j_kg / (4.0 * jnp.pi)


def parabolic_eff(deviation, width):
    """Efficiency factor max(1 - (deviation/width)², 0): 1 at zero deviation, 0 from ``width`` on.

    With deviation = spark retard from MBT it is the spark efficiency η_σ (Guzzella & Onder 2010,
    ch. 2); with λ - λ_best, the λ efficiency η_λ; with ω - ω_best, the speed factor η_ω.
    """
    return jnp.maximum(1.0 - (deviation / width) ** 2, 0.0)


def friction_mep_pa(speed_rad_s):
    """Barnes-Moss SI-engine friction mep, (0.97 + 0.15 N' + 0.05 N'²) bar with N' = N/1000 rpm (Heywood 1988)."""
    n = speed_rad_s * 60.0 / (2.0 * jnp.pi) / 1000.0
    return (0.97 + 0.15 * n + 0.05 * n * n) * 1e5


def pumping_mep_pa(exhaust_pressure_pa, intake_pressure_pa):
    """pmep = p_exhaust - p_intake: the ideal gas-exchange loop of a throttled engine."""
    return exhaust_pressure_pa - intake_pressure_pa


def torque_from_mep_nm(mep_pa, displacement_m3):
    """T = mep V_d / (4π) for a four-stroke engine (Arifin eq. 98 inverted)."""
    return mep_pa * displacement_m3 / (4.0 * jnp.pi)
