"""Power, mean piston speed and mean effective pressure (Kiencke & Nielsen, section 2.2.4).

Speeds are angular (rad/s) as everywhere in enginelab; the book's n (rev/s) is ω/(2π).
``strokes`` is 4 for a four-stroke engine (one power stroke every second revolution, the
book's factor 1/2 in eq. 2.76) and 2 for a two-stroke engine.
"""

from __future__ import annotations

import math

from .four_stroke import REVOLUTIONS_PER_CYCLE


def _revolutions_per_s(speed_rad_s):
    return speed_rad_s / (2.0 * math.pi)


def effective_power_w(specific_work_j_m3, displacement_m3, speed_rad_s, strokes=4):
    """P_e = w_e V_d n / 2 for a four-stroke engine (eq. 2.76); n/1 for a two-stroke."""
    return specific_work_j_m3 * displacement_m3 * _revolutions_per_s(speed_rad_s) * 2.0 / strokes


def mean_piston_speed_m_s(speed_rad_s, stroke_m):
    """s̄ = 4 n r = 2 n s with stroke s = 2r (eq. 2.77)."""
    return 2.0 * stroke_m * _revolutions_per_s(speed_rad_s)


def specific_power_w_m3(specific_work_j_m3, mean_piston_speed_m_s, stroke_m, strokes=4):
    """P_e/V_d = w_e s̄ / (8 r) for a four-stroke engine (eq. 2.78); w_e s̄ / (4 r) for a two-stroke."""
    return specific_work_j_m3 * mean_piston_speed_m_s / (stroke_m * strokes)


def mean_effective_pressure_pa(work_j, displacement_m3):
    """mep = W / V_d; numerically equal to the specific work w_e in J/m³."""
    return work_j / displacement_m3


def work_per_cycle_j(power_w, speed_rad_s, revolutions_per_cycle=REVOLUTIONS_PER_CYCLE):
    """W = P n_R / n with n = ω/2π (Arifin eq. 95-96; n_R = 2 for a four-stroke engine)."""
    return power_w * revolutions_per_cycle / _revolutions_per_s(speed_rad_s)


def mean_effective_pressure_from_torque_pa(torque_nm, displacement_m3, revolutions_per_cycle=REVOLUTIONS_PER_CYCLE):
    """mep = 2π n_R T / V_d (Arifin eq. 98; the paper's 6.28 is 2π): 4π T/V_d for a four-stroke."""
    return 2.0 * math.pi * revolutions_per_cycle * torque_nm / displacement_m3
