"""Fuels and the air-fuel ratio (Kiencke & Nielsen, section 3.1.2, eq. 3.14-3.18).

The fuel table (``data/fuels.yaml``) gives, for gasoline, diesel, natural gas, methanol,
ethanol, LPG and hydrogen, the lower heating value, the stoichiometric air-fuel ratio L_st,
the carbon mass fraction, the density and a surrogate formula CₓHᵧO_z, each with its source.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from importlib import resources

from ..errors import ParameterError, unknown_choice
from ..io import load_yaml
from . import gas
from .gas import ATOMIC_MASS_KG_MOL, DRY_AIR_MOLE_FRAC, IdealGas, molar_mass_kg_mol, species_molar_mass_kg_mol


@dataclasses.dataclass(frozen=True)
class Fuel:
    """Properties of one fuel; ``formula`` maps element to atoms per formula unit."""

    name: str
    formula: dict[str, float]
    formula_source: str
    lower_heating_value_j_kg: float
    stoichiometric_afr_ratio: float
    carbon_mass_frac: float
    density_kg_m3: float


@cache
def fuels() -> dict[str, Fuel]:
    """All bundled fuels by name."""
    data = load_yaml(resources.files("enginelab").joinpath("data/fuels.yaml").read_text())
    return {name: Fuel(name=name, **entry) for name, entry in data["fuels"].items()}


def fuel(name: str) -> Fuel:
    """One bundled fuel; an unknown name raises ParameterError with a did-you-mean."""
    table = fuels()
    if name not in table:
        raise ParameterError(unknown_choice("fuel", name, sorted(table)))
    return table[name]


def air_oxygen_mass_frac() -> float:
    """Mass fraction of O2 in dry air (composition of :data:`~enginelab.physics.gas.DRY_AIR_MOLE_FRAC`)."""
    total = sum(x * species_molar_mass_kg_mol(k) for k, x in DRY_AIR_MOLE_FRAC.items())
    return DRY_AIR_MOLE_FRAC["O2"] * species_molar_mass_kg_mol("O2") / total


def burned_gas(name: str) -> IdealGas:
    """Stoichiometric combustion products of a bundled fuel, with cp(T) (see :func:`.gas.burned_gas`)."""
    formula = fuel(name).formula
    return gas.burned_gas(formula.get("C", 0.0), formula.get("H", 0.0), formula.get("O", 0.0))


def stoichiometric_afr_from_formula(formula: dict[str, float]) -> float:
    """L_st = m_air/m_fuel for complete combustion of CₓHᵧO_z: (x + y/4 - z/2) M_O2 / (Y_O2 M_fuel)."""
    x, y, z = (formula.get(e, 0.0) for e in ("C", "H", "O"))
    o2_kg = (x + y / 4.0 - z / 2.0) * 2.0 * ATOMIC_MASS_KG_MOL["O"]
    return o2_kg / (air_oxygen_mass_frac() * molar_mass_kg_mol(formula))


def carbon_mass_frac_from_formula(formula: dict[str, float]) -> float:
    """Mass fraction of carbon in CₓHᵧO_z."""
    return formula.get("C", 0.0) * ATOMIC_MASS_KG_MOL["C"] / molar_mass_kg_mol(formula)


def air_fuel_ratio(lambda_ratio, stoichiometric_afr_ratio):
    """AFR = λ L_st (eq. 3.18: λ = m_a / (L_st m_f))."""
    return lambda_ratio * stoichiometric_afr_ratio


def lambda_from_afr(afr_ratio, stoichiometric_afr_ratio):
    """λ = AFR / L_st (eq. 3.18)."""
    return afr_ratio / stoichiometric_afr_ratio


def lambda_from_masses(air_mass_kg, fuel_mass_kg, stoichiometric_afr_ratio):
    """λ = m_a / (L_st m_f) (eq. 3.18); equals λ_a/λ_f of eq. 3.14-3.17."""
    return air_mass_kg / (stoichiometric_afr_ratio * fuel_mass_kg)

