"""The four-stroke cycle: each cylinder works once every two crankshaft revolutions, so a cycle is
4π of crank angle and ω/(4π) cycles pass per second (Kiencke & Nielsen section 2.2.4, the factor
1/2 of eq. 2.76; Arifin et al. eq. 14, 24, 85 and 95-98 with n_R = 2)."""

import math

import jax.numpy as jnp

#: crankshaft revolutions per working cycle of a four-stroke engine (n_R)
REVOLUTIONS_PER_CYCLE = 2
#: crank angle of one four-stroke cycle: 2π n_R = 4π
CYCLE_ANGLE_RAD = 2.0 * math.pi * REVOLUTIONS_PER_CYCLE


def per_cycle(flow, speed_rad_s):
    """A flow's amount per cycle, flow · 4π/ω; none at a standstill (a stalled engine runs no
    cycles)."""
    turning = speed_rad_s > 0.0
    return jnp.where(turning, flow * CYCLE_ANGLE_RAD / jnp.where(turning, speed_rad_s, 1.0), 0.0)
