"""Engine torque from fuel energy, friction and pumping (mean-value, four-stroke).

Indicated torque from the fuel burnt per cycle, T_i = η_i m_f H_l / (4π) — Arifin et al. eq. 85
in its fuel-mass form, with one cycle every two revolutions (eq. 95-98: mep = 4π T / V_d). The
efficiency is η_i = (η_0 + η_1 ω) η_λ η_σ: linear in speed, as Guzzella & Onder's (2010, ch. 2)
η_e(ω), and the λ and spark factors parabolas 1 - (deviation/width)², 1 at the best point and 0
at ``width`` from it (the spark parabola is Guzzella & Onder's; the λ factor follows the shape of
Kiencke & Nielsen Figure 3.4). Losses as mean effective pressures: friction
fmep = c_0 + c_1 N' + c_2 N'² (N' = N/1000 rpm) with the Barnes-Moss coefficients for SI engines
as defaults (Heywood 1988, ch. 13: 0.97, 0.15, 0.05 bar) and pumping pmep = p_exhaust - p_intake;
brake torque T_b = T_i - (fmep + pmep) V_d / (4π).
"""

from __future__ import annotations

import jax.numpy as jnp

from .four_stroke import CYCLE_ANGLE_RAD


def indicated_torque_nm(fuel_per_cycle_kg, lower_heating_value_j_kg, indicated_eff):
    """T_i = η_i m_f H_l / (4π), fuel per engine cycle (all cylinders)."""
    return indicated_eff * fuel_per_cycle_kg * lower_heating_value_j_kg / CYCLE_ANGLE_RAD


def parabolic_eff(deviation, width):
    """Efficiency factor max(1 - (deviation/width)², 0): 1 at zero deviation, 0 from ``width`` on.

    With deviation = spark retard from MBT it is the spark efficiency η_σ (Guzzella & Onder 2010,
    ch. 2); with λ - λ_best, the λ efficiency η_λ.
    """
    return jnp.maximum(1.0 - (deviation / width) ** 2, 0.0)


def friction_mep_pa(speed_rad_s, constant_pa=0.97e5, linear_pa=0.15e5, quadratic_pa=0.05e5):
    """fmep = c_0 + c_1 N' + c_2 N'², N' = N/1000 rpm; the defaults are the Barnes-Moss SI-engine
    correlation, (0.97 + 0.15 N' + 0.05 N'²) bar (Heywood 1988, ch. 13)."""
    n = speed_rad_s * 60.0 / (2.0 * jnp.pi) / 1000.0
    return constant_pa + linear_pa * n + quadratic_pa * n * n


def pumping_mep_pa(exhaust_pressure_pa, intake_pressure_pa):
    """pmep = p_exhaust - p_intake: the ideal gas-exchange loop of a throttled engine."""
    return exhaust_pressure_pa - intake_pressure_pa


def torque_from_mep_nm(mep_pa, displacement_m3):
    """T = mep V_d / (4π) for a four-stroke engine (Arifin eq. 98 inverted)."""
    return mep_pa * displacement_m3 / CYCLE_ANGLE_RAD
