"""Fuel metering: fuel per injection and injection time (Kiencke & Nielsen section 3.2.4).

Four-stroke, one injection per cylinder and cycle: a cylinder fires every two revolutions, so
there are ω·z/(4π) injections per second.
"""

from __future__ import annotations

import jax.numpy as jnp

from .four_stroke import CYCLE_ANGLE_RAD


def injections_per_s(speed_rad_s, cylinders):
    """ω z / (4π) injections per second (each of z cylinders once every two revolutions)."""
    return speed_rad_s * cylinders / CYCLE_ANGLE_RAD


def fuel_per_injection_kg(air_flow_kg_s, speed_rad_s, cylinders, lambda_ratio, stoichiometric_afr_ratio):
    """m_f = ṁ_a / (L_st λ) · 2/(n z) with n = ω/2π (eq. 3.31)."""
    return air_flow_kg_s / (stoichiometric_afr_ratio * lambda_ratio) / injections_per_s(speed_rad_s, cylinders)


def injector_flow_kg_s(effective_area_m2, fuel_density_kg_m3, pressure_difference_pa):
    """Flow of an open injector, ṁ = A_eff √(2 ρ_f Δp) (eq. 3.32: m_f ∝ t_inj √Δp)."""
    return effective_area_m2 * jnp.sqrt(2.0 * fuel_density_kg_m3 * jnp.maximum(pressure_difference_pa, 0.0))


def dead_time_s(battery_voltage_v, nominal_dead_time_s, nominal_voltage_v):
    """Opening delay Δt(U_B) of a solenoid injector (eq. 3.36), taken inversely proportional to the
    battery voltage: the coil current, and so the opening force, builds up with U_B."""
    return nominal_dead_time_s * nominal_voltage_v / battery_voltage_v


def injection_time_s(fuel_per_injection_kg, open_flow_kg_s, dead_time_s):
    """t_inj = m_f / ṁ_open + Δt(U_B) (eq. 3.32 and 3.36)."""
    return fuel_per_injection_kg / open_flow_kg_s + dead_time_s


def injected_fuel_kg(injection_time_s, open_flow_kg_s, dead_time_s):
    """Fuel delivered by one injection of length t_inj: ṁ_open (t_inj - Δt), never negative."""
    return open_flow_kg_s * jnp.maximum(injection_time_s - dead_time_s, 0.0)
