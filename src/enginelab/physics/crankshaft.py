"""Crankshaft rotational dynamics (Arifin et al. eq. 90 and 131).

I dω/dt = T_engine - K_l T_load - K_f ω: engine torque, a load scaled by the loading coefficient
K_l and a viscous friction K_f ω. Arifin writes "+ K_l Γ_load" (eq. 131) with a load that opposes
the engine; here the load torque is positive when it opposes the rotation.
"""

from __future__ import annotations


def speed_rate_rad_s2(engine_torque_nm, load_torque_nm, speed_rad_s, inertia_kg_m2, friction_nm_s=0.0,
                      load_ratio=1.0):
    """dω/dt = (T_e - K_l T_load - K_f ω)/I (eq. 90, 131)."""
    return (engine_torque_nm - load_ratio * load_torque_nm - friction_nm_s * speed_rad_s) / inertia_kg_m2


def power_w(torque_nm, speed_rad_s):
    """P = T ω (Arifin eq. 86 with 2πN = ω)."""
    return torque_nm * speed_rad_s
