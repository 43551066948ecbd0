"""Air into the cylinders: speed-density flow and air mass per cycle.

Arifin et al. eq. 14, ṁ = η_v V_d N p_m / (120 R ϑ_m) with N in rpm — here with ω in rad/s,
N/120 = ω/(4π) for a four-stroke engine (one intake stroke per cylinder every two revolutions) —
and the air mass per combustion cycle of Kiencke & Nielsen section 3.2.5, m_a = η_v V_d ρ_m
(eq. 3.37 with the volumetric efficiency standing for f0). The volumetric efficiency is a formula
in speed, a map over speed and manifold pressure, and the residual-gas factor of Guzzella & Onder
(2010, ch. 2).
"""

from __future__ import annotations

from .four_stroke import CYCLE_ANGLE_RAD
from .interpolation import bilinear


def speed_density_flow_kg_s(manifold_pressure_pa, manifold_temperature_k, speed_rad_s, displacement_m3,
                            volumetric_eff, gas_constant_j_kgk):
    """ṁ_cyl = η_v V_d (ω/4π) p_m/(R ϑ_m) (Arifin eq. 14, four-stroke), kg/s."""
    density = manifold_pressure_pa / (gas_constant_j_kgk * manifold_temperature_k)
    return volumetric_eff * displacement_m3 * speed_rad_s / CYCLE_ANGLE_RAD * density


def air_mass_per_cycle_kg(manifold_pressure_pa, manifold_temperature_k, displacement_m3, volumetric_eff,
                          gas_constant_j_kgk):
    """Air trapped per engine cycle (all cylinders), m_a = η_v V_d p_m/(R ϑ_m) (Kiencke & Nielsen eq. 3.37)."""
    return volumetric_eff * displacement_m3 * manifold_pressure_pa / (gas_constant_j_kgk * manifold_temperature_k)


def flow_from_mass_per_cycle_kg_s(mass_per_cycle_kg, speed_rad_s):
    """ṁ = m_cycle ω / (4π): a four-stroke engine completes one cycle every two revolutions."""
    return mass_per_cycle_kg * speed_rad_s / CYCLE_ANGLE_RAD


def volumetric_efficiency(speed_rad_s, peak_eff, peak_speed_rad_s, droop_ratio):
    """η_v(ω) = η_peak - droop ((ω - ω_peak)/ω_peak)²: a parabola in speed, the formula form of the
    volumetric efficiency of Arifin eq. 14 (a map over speed and pressure is the other form)."""
    return peak_eff - droop_ratio * ((speed_rad_s - peak_speed_rad_s) / peak_speed_rad_s) ** 2


def mapped_volumetric_efficiency(speed_rad_s, manifold_pressure_pa, speeds_rad_s, pressures_pa, table_eff):
    """η_v(ω, p_m) interpolated bilinearly in a map over speed (rows) and manifold pressure
    (columns), held at the map's edges outside it (the map form of Arifin eq. 14 and 17): along
    speed in each pressure column, then along pressure."""
    return bilinear(speed_rad_s, manifold_pressure_pa, speeds_rad_s, pressures_pa, table_eff)


def residual_gas_factor(manifold_pressure_pa, exhaust_pressure_pa, clearance_ratio, heat_capacity_ratio):
    """λ_lp = (V_c + V_d)/V_d - (V_c/V_d)(p_e/p_m)^(1/κ): the share of the displacement left for
    fresh charge once the residual gas in the clearance volume V_c has expanded from the exhaust
    pressure to the manifold pressure (Guzzella & Onder 2010, ch. 2); 1 for V_c = 0."""
    expansion = (exhaust_pressure_pa / manifold_pressure_pa) ** (1.0 / heat_capacity_ratio)
    return 1.0 + clearance_ratio * (1.0 - expansion)
