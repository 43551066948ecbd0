"""The single-zone cylinder: the first law for an open system of two ideal gases, fresh charge and
burned gas, mixed at one pressure and temperature, over crank angle.

Kiencke & Nielsen (2005) section 2.1, the first law (eq. 2.3) with enthalpy flows (eq. 2.8) for an
open system, and Heywood (1988) section 14.4, the single-zone model. The gas in the cylinder is
m_a of fresh charge (air, or air and fuel vapour taken with air's properties) and m_b of burned
gas (stoichiometric products, :func:`~enginelab.physics.gas.burned_gas`). Its sensible internal
energy is U = m_a u_a(T) + m_b u_b(T) (no heats of formation; the fuel's chemical energy enters as
its lower heating value, the heat of reaction at 298.15 K), so

    (m_a c_v,a + m_b c_v,b) dT/dα = dQ/dα - dQ_w/dα - p dV/dα + Σ h_j dm_j/dα - u_a dm_a/dα - u_b dm_b/dα

with the heat released by combustion Q, the wall heat Q_w, and each stream j (a valve, the burn)
bringing its masses of fresh and burned gas and its enthalpy. Flows are per radian of crank angle:
a flow in kg/s divided by ω.
"""

from __future__ import annotations

from typing import NamedTuple

import jax.numpy as jnp

from . import flow, gas
from .gas import IdealGas


class Stream(NamedTuple):
    """What a stream brings into the cylinder per radian: fresh and burned mass, and energy
    (enthalpy, or released heat), each negative when it leaves."""

    fresh_kg_rad: object
    burned_kg_rad: object
    energy_j_rad: object


def mixture_gas_constant_j_kgk(fresh: IdealGas, burned: IdealGas, burned_frac):
    """R = (1 - b) R_a + b R_b for a burned mass fraction b (ideal mixture by mass)."""
    return (1.0 - burned_frac) * fresh.gas_constant_j_kgk + burned_frac * burned.gas_constant_j_kgk


def mixture_heat_capacity_ratio(fresh: IdealGas, burned: IdealGas, burned_frac, temperature_k):
    """κ = c_p/c_v of the mixture, with c_p and c_v mass-weighted (eq. 2.28)."""
    cp = (1.0 - burned_frac) * gas.cp_j_kgk(fresh, temperature_k) + burned_frac * gas.cp_j_kgk(burned, temperature_k)
    return cp / (cp - mixture_gas_constant_j_kgk(fresh, burned, burned_frac))


def mixture_gas(fresh: IdealGas, burned: IdealGas, burned_frac) -> IdealGas:
    """The mixture at a fixed burned mass fraction b as one gas: R = (1 - b) R_a + b R_b and the
    polynomials' coefficients mass-weighted, R a = (1 - b) R_a a_a + b R_b a_b, so that its c_p, h
    and s° are the mixture's (eq. 2.28; the entropy of mixing the two, a constant at fixed b, left out).
    Both gases must share the temperature that splits their polynomials' ranges."""
    if fresh.t_mid_k != burned.t_mid_k:
        raise ValueError(f"the gases split their polynomials at {fresh.t_mid_k:g} K and {burned.t_mid_k:g} K")
    gas_constant = mixture_gas_constant_j_kgk(fresh, burned, burned_frac)

    def weighted(fresh_coefficients, burned_coefficients):
        return ((1.0 - burned_frac) * fresh.gas_constant_j_kgk * fresh_coefficients
                + burned_frac * burned.gas_constant_j_kgk * burned_coefficients) / gas_constant
    return IdealGas(gas_constant, weighted(fresh.coefficients_low, burned.coefficients_low),
                    weighted(fresh.coefficients_high, burned.coefficients_high), f"{fresh.name} and {burned.name}",
                    max(fresh.t_min_k, burned.t_min_k), fresh.t_mid_k, min(fresh.t_max_k, burned.t_max_k),
                    fresh.constant_cp and burned.constant_cp)


def mixture_enthalpy_j_kg(fresh: IdealGas, burned: IdealGas, burned_frac, temperature_k):
    """Sensible enthalpy of the mixture, (1 - b) h_s,a(T) + b h_s,b(T)."""
    return ((1.0 - burned_frac) * gas.sensible_enthalpy_j_kg(fresh, temperature_k)
            + burned_frac * gas.sensible_enthalpy_j_kg(burned, temperature_k))


def temperature_rate_k_rad(fresh_kg, burned_kg, temperature_k, fresh: IdealGas, burned: IdealGas, energy_j_rad,
                           fresh_rate_kg_rad, burned_rate_kg_rad):
    """dT/dα = (dE/dα - u_a dm_a/dα - u_b dm_b/dα)/(m_a c_v,a + m_b c_v,b), with dE/dα the heat,
    work and enthalpy the cylinder gains per radian (the first law above)."""
    heat_capacity = fresh_kg * gas.cv_j_kgk(fresh, temperature_k) + burned_kg * gas.cv_j_kgk(burned, temperature_k)
    composition = (gas.sensible_internal_energy_j_kg(fresh, temperature_k) * fresh_rate_kg_rad
                   + gas.sensible_internal_energy_j_kg(burned, temperature_k) * burned_rate_kg_rad)
    return (energy_j_rad - composition) / heat_capacity


def valve_stream(area_m2, discharge_coefficient_ratio, port_pressure_pa, port_temperature_k, port_burned_frac,
                 pressure_pa, temperature_k, burned_frac, fresh: IdealGas, burned: IdealGas, speed_rad_s,
                 laminar_pressure_ratio) -> Stream:
    """The stream through a valve between a port (manifold side) and the cylinder, positive inwards:
    compressible orifice flow (Arifin eq. 8-11) with the upstream side's gas constant and κ; what
    flows in has the port's composition and enthalpy, what flows out the cylinder's."""
    inward = port_pressure_pa >= pressure_pa
    up_frac = jnp.where(inward, port_burned_frac, burned_frac)
    up_temperature = jnp.where(inward, port_temperature_k, temperature_k)
    kappa = mixture_heat_capacity_ratio(fresh, burned, up_frac, up_temperature)
    rate = flow.orifice_mass_flow_kg_s(area_m2, discharge_coefficient_ratio, port_pressure_pa, port_temperature_k,
                                       pressure_pa, temperature_k, mixture_gas_constant_j_kgk(fresh, burned, up_frac),
                                       kappa, laminar_pressure_ratio) / speed_rad_s
    enthalpy = mixture_enthalpy_j_kg(fresh, burned, up_frac, up_temperature)
    return Stream((1.0 - up_frac) * rate, up_frac * rate, enthalpy * rate)


def burn_stream(fuel_rate_kg_rad, lower_heating_value_j_kg, stoichiometric_afr_ratio, premixed) -> Stream:
    """The burn as a stream: fuel burning at ``fuel_rate_kg_rad`` releases its lower heating value
    and turns itself and its stoichiometric air, L_st per kg, into burned gas. ``premixed`` (SI):
    the fuel was part of the fresh charge, which loses 1 + L_st per kg; otherwise (CI) it is
    injected as it burns (its sensible enthalpy taken as zero) and the fresh charge loses L_st."""
    burned_rate = (1.0 + stoichiometric_afr_ratio) * fuel_rate_kg_rad
    fresh_rate = -jnp.where(premixed, burned_rate, stoichiometric_afr_ratio * fuel_rate_kg_rad)
    return Stream(fresh_rate, burned_rate, lower_heating_value_j_kg * fuel_rate_kg_rad)
