"""A map-based engine: full-load and motoring torque curves, a fuel map or an efficiency curve, and
a first-order torque response.

The steady engine of a vehicle model as GT-POWER's and Simulink Powertrain Blockset's mapped
engines and FASTSim describe it: what it can deliver at a speed (full-load curve), what it takes to
turn it unfired (motoring curve, negative), what it burns at a speed and torque (a fuel-rate map
over speed × brake torque, Luo et al. section 2's cycle-fuel map, or an efficiency curve over the
share of maximum power, as FASTSim's), and how fast its torque follows a demand (a first-order
lag, the intake filling and turbo lag of a mean-value engine in one time constant).
"""

from __future__ import annotations

import jax.numpy as jnp

from .interpolation import bilinear, curve


def torque_demand_nm(pedal_frac, full_load_torque_nm, motoring_torque_nm):
    """T = T_motor + pedal (T_full - T_motor): the pedal's share of the torque range at this speed
    (pedal 0: overrun with the fuel cut, pedal 1: full load)."""
    return motoring_torque_nm + pedal_frac * (full_load_torque_nm - motoring_torque_nm)


def pedal_for_torque_frac(torque_nm, full_load_torque_nm, motoring_torque_nm):
    """The pedal that asks for ``torque_nm`` (the inverse of :func:`torque_demand_nm`), held in [0, 1]."""
    return jnp.clip((torque_nm - motoring_torque_nm) / (full_load_torque_nm - motoring_torque_nm), 0.0, 1.0)


def torque_rate_nm_s(torque_nm, demand_nm, time_constant_s):
    """dT/dt = (T_demand - T)/τ: the first-order torque response."""
    return (demand_nm - torque_nm) / time_constant_s


def mapped_fuel_flow_kg_s(speed_rad_s, torque_nm, map_speed_rad_s, map_torque_nm, map_fuel_flow_kg_s):
    """Fuel flow from a map over speed (rows) and brake torque (columns), bilinear and held at
    its edges, never below zero (a map's extrapolated corner must not give fuel back)."""
    return jnp.maximum(bilinear(speed_rad_s, torque_nm, map_speed_rad_s, map_torque_nm, map_fuel_flow_kg_s), 0.0)


def fuel_power_from_efficiency_w(brake_power_w, rated_power_w, power_frac_nodes, efficiency_nodes, idle_fuel_power_w):
    """Fuel power P_fuel = P_b / η(P_b / P_rated) for P_b > 0, the idle fuel power otherwise: an
    engine described by its brake efficiency over the share of rated power, as FASTSim's
    (Brooker et al., NREL/CP-5400-63623, 2015)."""
    positive = jnp.maximum(brake_power_w, 0.0)
    efficiency = curve(positive / rated_power_w, power_frac_nodes, efficiency_nodes)
    return jnp.where(brake_power_w > 0.0, positive / efficiency, idle_fuel_power_w)


def curve_torque_nm(speed_rad_s, curve_speed_rad_s, curve_torque_nm):
    """A torque curve over speed (full-load or motoring), linear between its points and held at its ends."""
    return curve(speed_rad_s, curve_speed_rad_s, curve_torque_nm)
