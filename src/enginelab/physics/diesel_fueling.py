"""The fuel a diesel's injection pump or ECU gives: pedal, droop governor and smoke limiter.

A diesel has no throttle: its torque follows the fuel per cycle, which the pedal sets as a share of
the full-load fuel. A droop (proportional) governor takes fuel away above the rated speed, linearly
to none at high idle, so that the engine cannot over-speed. The smoke limiter caps the fuel at
λ ≥ λ_smoke for the air the cylinders receive (λ = ṁ_a/(L_st ṁ_f), Kiencke & Nielsen eq. 3.18): a
turbocharged engine then waits for its boost, Luo et al.'s turbo lag.
"""

from __future__ import annotations

import jax.numpy as jnp

from .four_stroke import CYCLE_ANGLE_RAD


def droop_governor_frac(speed_rad_s, rated_speed_rad_s, high_idle_speed_rad_s):
    """Share of the fuel the governor allows: 1 up to the rated speed, 0 from high idle on, linear between."""
    return jnp.clip((high_idle_speed_rad_s - speed_rad_s) / (high_idle_speed_rad_s - rated_speed_rad_s), 0.0, 1.0)


def demanded_fuel_flow_kg_s(pedal_frac, full_load_fuel_kg, speed_rad_s, governor_frac):
    """ṁ_f = pedal × governor × m_f,full ω/(4π): fuel per cycle times cycles per second (four-stroke)."""
    return pedal_frac * governor_frac * full_load_fuel_kg * speed_rad_s / CYCLE_ANGLE_RAD


def smoke_limited_fuel_flow_kg_s(air_flow_kg_s, stoichiometric_afr_ratio, smoke_limit_lambda_ratio):
    """The most fuel the air allows at λ = λ_smoke: ṁ_a/(L_st λ_smoke)."""
    return air_flow_kg_s / (stoichiometric_afr_ratio * smoke_limit_lambda_ratio)
