"""Road load: the force and power a vehicle needs to hold its speed.

Arifin et al. eq. 93 (after Heywood 1988, pp. 48-50): P_r = (C_r M_v g + ½ ρ_a C_D A_v S_v²) S_v,
rolling resistance plus aerodynamic drag, here with the grade resistance M_v g sin θ added and the
rolling resistance on the normal force M_v g cos θ (θ = atan(grade), grade the rise over run).
For a vehicle moving forwards (S_v ≥ 0). Eq. 94 is the same in engineering units (kW, km/h),
P_r = (2.73 C_r M_v + 0.0126 C_D A_v S_v²) S_v × 10⁻³ — printed in the seed without the square of
S_v in the drag term — for g = 9.81 m/s² and ρ_a = 1.18 kg/m³.
"""

from __future__ import annotations

import jax.numpy as jnp

#: standard gravity, m/s² (CGPM 1901, exact)
STANDARD_GRAVITY_M_S2 = 9.80665


def rolling_resistance_n(mass_kg, rolling_resistance_ratio, grade_frac=0.0, gravity_m_s2=STANDARD_GRAVITY_M_S2):
    """C_r M_v g cos θ: the tyres' rolling resistance on the road's normal force."""
    return rolling_resistance_ratio * mass_kg * gravity_m_s2 * jnp.cos(jnp.arctan(grade_frac))


def aerodynamic_drag_n(speed_m_s, drag_coefficient_ratio, frontal_area_m2, air_density_kg_m3):
    """½ ρ_a C_D A_v S_v² (Arifin eq. 93's second term)."""
    return 0.5 * air_density_kg_m3 * drag_coefficient_ratio * frontal_area_m2 * speed_m_s ** 2


def grade_resistance_n(mass_kg, grade_frac, gravity_m_s2=STANDARD_GRAVITY_M_S2):
    """M_v g sin θ, θ = atan(grade): the weight's component down the slope."""
    return mass_kg * gravity_m_s2 * jnp.sin(jnp.arctan(grade_frac))


def road_load_force_n(speed_m_s, mass_kg, rolling_resistance_ratio, drag_coefficient_ratio, frontal_area_m2,
                      air_density_kg_m3, grade_frac=0.0, gravity_m_s2=STANDARD_GRAVITY_M_S2):
    """Rolling resistance + aerodynamic drag + grade resistance at a forward speed."""
    return (rolling_resistance_n(mass_kg, rolling_resistance_ratio, grade_frac, gravity_m_s2)
            + aerodynamic_drag_n(speed_m_s, drag_coefficient_ratio, frontal_area_m2, air_density_kg_m3)
            + grade_resistance_n(mass_kg, grade_frac, gravity_m_s2))


def road_load_power_w(speed_m_s, mass_kg, rolling_resistance_ratio, drag_coefficient_ratio, frontal_area_m2,
                      air_density_kg_m3, grade_frac=0.0, gravity_m_s2=STANDARD_GRAVITY_M_S2):
    """P_r = F_road S_v (Arifin eq. 93, with the grade)."""
    return speed_m_s * road_load_force_n(speed_m_s, mass_kg, rolling_resistance_ratio, drag_coefficient_ratio,
                                         frontal_area_m2, air_density_kg_m3, grade_frac, gravity_m_s2)


def trace_wheel_torque_nm(acceleration_m_s2, road_load_force_n, mass_kg, rotating_inertia_kg_m2, wheel_radius_m):
    """The wheels' torque that gives a vehicle an acceleration against its road load, worked back
    from a speed trace (FASTSim's method, Brooker et al., NREL/CP-5400-63623, 2015; the road load of
    Arifin eq. 93): T_w = ((M_v + J/r²) a + F_road) r, J the rotating parts' inertia at the wheels."""
    return ((mass_kg + rotating_inertia_kg_m2 / wheel_radius_m ** 2) * acceleration_m_s2
            + road_load_force_n) * wheel_radius_m
