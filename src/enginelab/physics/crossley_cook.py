"""The mean-value SI engine of Crossley & Cook (1991), with its published coefficients.

P. R. Crossley and J. A. Cook, "A nonlinear engine model for drivetrain system development",
IEE Int. Conf. Control 91, pp. 921-925; the regression torque is Arifin et al. eq. 89. Units of the
regressions are the paper's (g/s, bar, rad/s, degrees); the functions take and return SI.
"""

from __future__ import annotations

import jax.numpy as jnp

#: Manifold filling constant RT/V_m of the paper, bar per gram (dp_m/dt = 0.41328 (ṁ_ai - ṁ_ao)).
MANIFOLD_BAR_PER_G = 0.41328
#: Published initial state: engine speed 209 rad/s, manifold pressure 0.543 bar.
INITIAL_SPEED_RAD_S = 209.0
INITIAL_MANIFOLD_PRESSURE_PA = 0.543e5
#: Crankshaft inertia, kg·m².
INERTIA_KG_M2 = 0.14
_G = 1e-3  # kg per g
_BAR = 1e5  # Pa per bar


def angle_factor_kg_s(angle_rad):
    """f(θ) = 2.821 - 0.05231 θ + 0.10299 θ² - 0.00063 θ³ g/s with θ in degrees (Crossley & Cook 1991).

    The cubic coefficient is -0.00063, as in the Simulink and Modelica versions of the model; the
    paper prints -0.0063.
    """
    theta = jnp.degrees(angle_rad)
    return _G * (2.821 - 0.05231 * theta + 0.10299 * theta ** 2 - 0.00063 * theta ** 3)


def pressure_factor(manifold_pressure_pa, ambient_pressure_pa=1.0e5):
    """g(p_m) of Crossley & Cook (1991): 1 for p_m ≤ p0/2, 2√(r - r²) with r = p_m/p0 up to p0, and
    the mirror image -2√(r' - r'²), r' = p0/p_m, for reverse flow up to 2 p0 (then -1)."""
    r = manifold_pressure_pa / ambient_pressure_pa
    forward = 2.0 * jnp.sqrt(jnp.clip(r - r * r, 1e-300, None))
    inverse = 1.0 / r
    reverse = -2.0 * jnp.sqrt(jnp.clip(inverse - inverse * inverse, 1e-300, None))
    return jnp.where(r <= 0.5, 1.0, jnp.where(r <= 1.0, forward, jnp.where(r <= 2.0, reverse, -1.0)))


def throttle_flow_kg_s(angle_rad, manifold_pressure_pa, ambient_pressure_pa=1.0e5):
    """ṁ_ai = f(θ) g(p_m) (Crossley & Cook 1991), kg/s."""
    return angle_factor_kg_s(angle_rad) * pressure_factor(manifold_pressure_pa, ambient_pressure_pa)


def manifold_pressure_rate_pa_s(inflow_kg_s, outflow_kg_s):
    """dp_m/dt = 0.41328 bar/g · (ṁ_ai - ṁ_ao) (Crossley & Cook 1991), Pa/s."""
    return MANIFOLD_BAR_PER_G * _BAR / _G * (inflow_kg_s - outflow_kg_s)


def port_flow_kg_s(speed_rad_s, manifold_pressure_pa):
    """ṁ_ao = -0.366 + 0.08979 N p_m - 0.0337 N p_m² + 0.0001 N² p_m g/s, N in rad/s, p_m in bar."""
    n, p = speed_rad_s, manifold_pressure_pa / _BAR
    return _G * (-0.366 + 0.08979 * n * p - 0.0337 * n * p ** 2 + 0.0001 * n ** 2 * p)


def torque_nm(charge_kg, air_fuel_ratio, spark_advance_rad, speed_rad_s):
    """Brake torque regression (Crossley & Cook 1991; Arifin eq. 89), N·m:

    T = -181.3 + 379.36 m_a + 21.91 AFR - 0.85 AFR² + 0.26 σ - 0.0028 σ² + 0.027 N - 0.000107 N²
        + 0.00048 N σ + 2.55 σ m_a - 0.05 σ² m_a,

    with the cylinder charge m_a in g, σ in degrees before TDC and N in rad/s.
    """
    m, afr, sigma, n = charge_kg / _G, air_fuel_ratio, jnp.degrees(spark_advance_rad), speed_rad_s
    return (-181.3 + 379.36 * m + 21.91 * afr - 0.85 * afr ** 2 + 0.26 * sigma - 0.0028 * sigma ** 2
            + 0.027 * n - 0.000107 * n ** 2 + 0.00048 * n * sigma + 2.55 * sigma * m - 0.05 * sigma ** 2 * m)
