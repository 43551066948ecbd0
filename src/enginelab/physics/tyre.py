"""The tyre's longitudinal force: Pacejka's Magic Formula on a slip that relaxes over a length.

The force a driven or braked tyre passes to the road grows with its longitudinal slip
κ = (ω r - v) / |v| up to a peak, μ N, and falls beyond it, as the tyre spins or locks
(Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, eq. 4.49; Pacejka & Bakker 1992):

    F_x = D N sin(C arctan(B κ - E (B κ - arctan(B κ)))),

with the stiffness factor B, the shape factor C, the peak factor D (the road's friction
coefficient) and the curvature factor E. The slip itself lags behind the kinematic one over the
relaxation length σ (Pacejka 2012 §7.2, the first-order transient model):

    σ dκ/dt + |v| κ = ω r - v,

which stays finite at rest, where the kinematic slip is not defined.
"""

from __future__ import annotations

import jax.numpy as jnp


def magic_formula_force_n(slip_ratio, normal_force_n, stiffness_factor_ratio, shape_factor_ratio,
                          peak_friction_ratio, curvature_factor_ratio):
    """F_x = D N sin(C arctan(B κ - E (B κ - arctan(B κ)))) (Pacejka 2012 eq. 4.49)."""
    b_kappa = stiffness_factor_ratio * slip_ratio
    return peak_friction_ratio * normal_force_n * jnp.sin(shape_factor_ratio * jnp.arctan(
        b_kappa - curvature_factor_ratio * (b_kappa - jnp.arctan(b_kappa))))


def slip_rate_per_s(wheel_speed_rad_s, radius_m, speed_m_s, slip_ratio, relaxation_length_m):
    """dκ/dt = (ω r - v - |v| κ) / σ: the slip relaxing to the kinematic (ω r - v) / |v| (Pacejka 2012 §7.2)."""
    return (wheel_speed_rad_s * radius_m - speed_m_s - jnp.abs(speed_m_s) * slip_ratio) / relaxation_length_m
