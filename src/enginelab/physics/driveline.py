"""Driveline: gearbox, final drive and torque converter.

Gearbox, Luo et al. eq. 5-6: T_i - J dN_i/dt = T_o / i_g and N_i = N_o i_g, here with the gear's
losses as an efficiency η on the power that flows through it (T_o = η i_g (T_i - J dN_i/dt) when the
engine drives, T_o = i_g (T_i - J dN_i/dt) / η when the wheels drive the engine). A final drive is
the same with its own ratio.

Torque converter, steady characteristics (Luo et al. eq. 3-4 without their fluid-acceleration
terms): the pump absorbs T_P = C(ν) ω_P², C the capacity factor over the speed ratio ν = ω_T/ω_P,
and the turbine gives T_T = μ(ν) T_P, μ the torque ratio (Eriksson & Nielsen, Modeling and Control
of Engines and Drivelines, 2014, section 14.8).
Luo's fluid inertias J_Py, J_Ty add to the pump's and the turbine's inertias.

"""

from __future__ import annotations

import jax.numpy as jnp

from .interpolation import curve


def gearbox_input_speed_rad_s(output_speed_rad_s, ratio):
    """N_i = N_o i_g (Luo eq. 6)."""
    return output_speed_rad_s * ratio


def gearbox_output_torque_nm(input_torque_nm, input_acceleration_rad_s2, ratio, efficiency_frac, inertia_kg_m2):
    """T_o = i_g (T_i - J dN_i/dt) (Luo eq. 5) times η when power flows to the output, divided by η
    when it flows back (a coasting vehicle turning the engine)."""
    through = ratio * (input_torque_nm - inertia_kg_m2 * input_acceleration_rad_s2)
    return jnp.where(through >= 0.0, through * efficiency_frac, through / efficiency_frac)


def converter_speed_ratio(pump_speed_rad_s, turbine_speed_rad_s):
    """ν = ω_T / ω_P, the pump's speed held at least 1 rad/s (an engine at rest)."""
    return turbine_speed_rad_s / jnp.maximum(pump_speed_rad_s, 1.0)


def converter_torque_ratio(pump_speed_rad_s, turbine_speed_rad_s, ratio_nodes, torque_ratio_nodes):
    """μ(ν) while the pump drives (ν ≤ 1), 1 when the turbine does."""
    nu = converter_speed_ratio(pump_speed_rad_s, turbine_speed_rad_s)
    return jnp.where(nu <= 1.0, curve(nu, ratio_nodes, torque_ratio_nodes), 1.0)


def converter_torques_nm(pump_speed_rad_s, turbine_speed_rad_s, ratio_nodes, capacity_nodes_nm_s2,
                         torque_ratio_nodes):
    """(T_P, T_T) of a torque converter: T_P = C(ν) ω_P², T_T = μ(ν) T_P with ν = ω_T/ω_P ≤ 1
    (Eriksson & Nielsen section 14.8). When the turbine turns faster (ν > 1, the wheels driving the
    engine) the turbine works as the pump: T_P = T_T = -C(1/ν) ω_T², the coupling's torque ratio
    being 1. The curves are held at their ends; the converter carries nothing at rest."""
    pump, turbine = jnp.maximum(pump_speed_rad_s, 0.0), jnp.maximum(turbine_speed_rad_s, 0.0)
    driving = pump >= turbine
    faster, slower = jnp.maximum(pump, turbine), jnp.minimum(pump, turbine)
    nu = slower / jnp.maximum(faster, 1e-9)
    magnitude = curve(nu, ratio_nodes, capacity_nodes_nm_s2) * faster ** 2
    pump_torque = jnp.where(driving, magnitude, -magnitude)
    return pump_torque, jnp.where(driving, curve(nu, ratio_nodes, torque_ratio_nodes), 1.0) * pump_torque
