"""Gaseous fuel (CNG) injected into the intake manifold, and backflow of the charge.

Arifin et al., eq. 23-25 and 47 (injector flow from the regulator pressure, after Kracke 1992) and
eq. 48-54 (stratification and backflow of fresh charge during valve overlap).

Arifin's eq. 25/47, ṁ = C_D A (2 ρ Δp)^½ with Δp = p_reg - p_m, treats the gas as incompressible.
With the regulator 3-5 bar above the manifold the pressure ratio p_m/p_reg is far below the
critical ratio (0.54 for methane), so a real nozzle is choked and its flow does not depend on p_m;
:func:`choked_nozzle_flow_kg_s` gives that, from :mod:`.flow`.
"""

from __future__ import annotations

import jax.numpy as jnp

from . import flow
from .four_stroke import per_cycle

#: Methane as an ideal gas: R = R_u / 16.043 g/mol, κ at 300 K (NASA TM-4513 cp).
METHANE_GAS_CONSTANT_J_KGK = 518.28
METHANE_HEAT_CAPACITY_RATIO = 1.303


def incompressible_nozzle_flow_kg_s(area_m2, discharge_coefficient_ratio, gas_density_kg_m3, regulator_pressure_pa,
                                    manifold_pressure_pa):
    """ṁ_cng = A_noz C_D (2 ρ_cng Δp)^½, Δp = p_reg - p_m (Arifin eq. 25, 47)."""
    difference = jnp.maximum(regulator_pressure_pa - manifold_pressure_pa, 0.0)
    return area_m2 * discharge_coefficient_ratio * jnp.sqrt(2.0 * gas_density_kg_m3 * difference)


def choked_nozzle_flow_kg_s(area_m2, discharge_coefficient_ratio, regulator_pressure_pa, gas_temperature_k,
                            manifold_pressure_pa, gas_constant_j_kgk=METHANE_GAS_CONSTANT_J_KGK,
                            heat_capacity_ratio=METHANE_HEAT_CAPACITY_RATIO):
    """Compressible nozzle flow (Arifin eq. 8-11 applied to the gas): choked, and so independent of
    the manifold pressure, while p_m/p_reg is below the critical ratio."""
    return flow.orifice_mass_flow_kg_s(area_m2, discharge_coefficient_ratio, regulator_pressure_pa, gas_temperature_k,
                                       manifold_pressure_pa, gas_temperature_k, gas_constant_j_kgk,
                                       heat_capacity_ratio)


def open_injector_flow_kg_s(manifold_pressure_pa, regulator_offset_pa, gas_temperature_k, area_m2,
                            discharge_coefficient_ratio, choked_frac):
    """Flow of one open gas injector fed by a regulator held ``regulator_offset_pa`` above the
    manifold: a blend, by ``choked_frac``, of the choked nozzle (Arifin eq. 8-11) and Arifin's
    incompressible nozzle (eq. 25, 47) with the gas density at the regulator pressure."""
    regulator = manifold_pressure_pa + regulator_offset_pa
    density = regulator / (METHANE_GAS_CONSTANT_J_KGK * gas_temperature_k)
    incompressible = incompressible_nozzle_flow_kg_s(area_m2, discharge_coefficient_ratio, density, regulator,
                                                     manifold_pressure_pa)
    choked = choked_nozzle_flow_kg_s(area_m2, discharge_coefficient_ratio, regulator, gas_temperature_k,
                                     manifold_pressure_pa)
    return choked_frac * choked + (1.0 - choked_frac) * incompressible


def gas_per_injection_kg(air_flow_kg_s, speed_rad_s, cylinders, lambda_ratio, stoichiometric_afr_ratio):
    """m_cng = ṁ_a/(L_SR λ N) · 2/CC (Arifin eq. 23, N in rev/s = ω/2π); none at a standstill (a
    stalled engine draws no air)."""
    return per_cycle(air_flow_kg_s / (stoichiometric_afr_ratio * lambda_ratio), speed_rad_s) / cylinders


def stratification_ratio(air_mass_kg, gas_mass_kg):
    """ζ_f = (2 m_a + m_cng)/(m_a + m_cng) (Arifin eq. 48 with equal densities, eq. 50-52); 1 ≤ ζ_f ≤ 2."""
    return (2.0 * air_mass_kg + gas_mass_kg) / (air_mass_kg + gas_mass_kg)


def backflow_mass_kg(air_mass_kg, gas_mass_kg, backflow_frac):
    """m_b,f = φ ζ_f m_a (Arifin eq. 51): fresh charge pushed back into the manifold during overlap."""
    return backflow_frac * stratification_ratio(air_mass_kg, gas_mass_kg) * air_mass_kg


def trapped_charge_kg(air_mass_kg, gas_mass_kg, backflow_frac):
    """m_c = m_a + m_cng - m_b,f (Arifin eq. 54)."""
    return air_mass_kg + gas_mass_kg - backflow_mass_kg(air_mass_kg, gas_mass_kg, backflow_frac)
