"""Ideal gases: the gas law and caloric properties, constant or temperature-dependent.

Kiencke & Nielsen (2005), section 2.1: ideal-gas law (eq. 2.1), heat (2.2), first law (2.3),
enthalpy (2.8), specific heats (2.13-2.22), R = cp - cv (2.27) and κ = cp/cv (2.28).

A gas is described by an :class:`IdealGas` — a JAX pytree holding its specific gas constant
and a NASA 7-coefficient polynomial per temperature range (McBride, Gordon & Reno, NASA
TM-4513, 1993). A constant-property gas is the same polynomial with cp/R = κ/(κ-1) and no
temperature terms, so every process integrates cp(T) exactly in either case.

Temperature-dependent gases are valid over 200-3500 K. Called with concrete values outside that
range a property function raises :class:`~enginelab.errors.ParameterError`; inside ``jit`` it
returns NaN, which the caller reports.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from importlib import resources

import jax
import jax.numpy as jnp
import numpy as np

from ..errors import ParameterError, Problem
from ..io import load_yaml
from ..units import MOLAR_GAS_CONSTANT_J_MOLK, STANDARD_PRESSURE_PA

#: Standard atomic weights, kg/mol (IUPAC, abridged values).
ATOMIC_MASS_KG_MOL = {"C": 12.011e-3, "H": 1.008e-3, "N": 14.007e-3, "O": 15.999e-3, "Ar": 39.948e-3}

#: Mole fractions of dry air (N2, O2, Ar, CO2), the composition used for "air".
DRY_AIR_MOLE_FRAC = {"N2": 0.78084, "O2": 0.20946, "Ar": 0.00934, "CO2": 0.00036}

#: Reference temperature of the constant-property gas: h = 0 and s° = 0 there, K.
REFERENCE_TEMPERATURE_K = 298.15


@dataclasses.dataclass(frozen=True)
class IdealGas:
    """An ideal gas: specific gas constant R and NASA-7 coefficients a1..a7 of cp/R, h/RT, s°/R.

    ``coefficients_low`` apply below ``t_mid_k``, ``coefficients_high`` above it; the polynomial
    is trusted on [``t_min_k``, ``t_max_k``]. ``constant_cp`` marks a gas whose cp has no
    temperature terms (known when it is built, so compiled code can use it).
    """

    gas_constant_j_kgk: jax.Array
    coefficients_low: jax.Array
    coefficients_high: jax.Array
    name: str = "gas"
    t_min_k: float = 0.0
    t_mid_k: float = 1000.0
    t_max_k: float = float("inf")
    constant_cp: bool = False


jax.tree_util.register_dataclass(
    IdealGas, data_fields=["gas_constant_j_kgk", "coefficients_low", "coefficients_high"],
    meta_fields=["name", "t_min_k", "t_mid_k", "t_max_k", "constant_cp"])


def constant_property_gas(heat_capacity_ratio: float = 1.4, gas_constant_j_kgk: float = 287.05,
                          name: str = "air standard") -> IdealGas:
    """Gas with constant cp = κR/(κ-1) and cv = R/(κ-1) (eq. 2.27, 2.28).

    h and s° are zero at :data:`REFERENCE_TEMPERATURE_K`; only differences matter.
    """
    kappa = jnp.asarray(heat_capacity_ratio, dtype=float)
    cp_over_r = kappa / (kappa - 1.0)
    t_ref = REFERENCE_TEMPERATURE_K
    zero = jnp.zeros_like(cp_over_r)
    coefficients = jnp.stack([cp_over_r, zero, zero, zero, zero,
                              -cp_over_r * t_ref, -cp_over_r * jnp.log(t_ref)], axis=-1)
    return IdealGas(jnp.asarray(gas_constant_j_kgk, dtype=float), coefficients, coefficients, name,
                    constant_cp=True)


@cache
def _species_table() -> dict:
    text = resources.files("enginelab").joinpath("data/thermo/nasa7_species.yaml").read_text()
    return load_yaml(text)


def molar_mass_kg_mol(composition: dict[str, float]) -> float:
    """Molar mass from an elemental composition such as ``{"C": 1, "O": 2}``."""
    return sum(ATOMIC_MASS_KG_MOL[element] * count for element, count in composition.items())


def species_molar_mass_kg_mol(species: str) -> float:
    """Molar mass of one species of the NASA table ("N2", "O2", "Ar", "CO2", "H2O")."""
    return molar_mass_kg_mol(_species_table()["species"][species]["composition"])


def mixture(mole_fractions: dict[str, float], name: str) -> IdealGas:
    """Ideal-gas mixture of NASA-7 species (McBride et al. 1993) with the given mole fractions.

    Molar properties add with the mole fractions; the ideal entropy of mixing, -Σ xᵢ ln xᵢ, goes
    into a7. The result is mass-specific (divided by the mixture molar mass).
    """
    table = _species_table()
    unknown = sorted(set(mole_fractions) - set(table["species"]))
    if unknown:
        raise ParameterError(Problem("species", unknown, f"known species: {sorted(table['species'])}"))
    total = sum(mole_fractions.values())
    x = {k: v / total for k, v in mole_fractions.items() if v > 0.0}
    molar_mass = sum(xi * species_molar_mass_kg_mol(k) for k, xi in x.items())
    mixing = -sum(xi * np.log(xi) for xi in x.values())
    low = sum(xi * np.asarray(table["species"][k]["low"]) for k, xi in x.items())
    high = sum(xi * np.asarray(table["species"][k]["high"]) for k, xi in x.items())
    low[6] += mixing
    high[6] += mixing
    return IdealGas(jnp.asarray(MOLAR_GAS_CONSTANT_J_MOLK / molar_mass), jnp.asarray(low),
                    jnp.asarray(high), name, table["t_min_k"], table["t_mid_k"], table["t_max_k"])


def air() -> IdealGas:
    """Dry air (N2, O2, Ar, CO2 as :data:`DRY_AIR_MOLE_FRAC`) with cp(T) from NASA TM-4513."""
    return mixture(DRY_AIR_MOLE_FRAC, "air")


def burned_gas(carbon_atoms: float, hydrogen_atoms: float, oxygen_atoms: float = 0.0) -> IdealGas:
    """Products of complete stoichiometric combustion of CₓHᵧO_z in dry air (no dissociation).

    CₓHᵧO_z + a (O2 + air N2, Ar, CO2) → CO2 + H2O + N2 + Ar with a = x + y/4 - z/2.
    """
    o2_needed = carbon_atoms + hydrogen_atoms / 4.0 - oxygen_atoms / 2.0
    air_moles = o2_needed / DRY_AIR_MOLE_FRAC["O2"]
    products = {
        "CO2": carbon_atoms + air_moles * DRY_AIR_MOLE_FRAC["CO2"],
        "H2O": hydrogen_atoms / 2.0,
        "N2": air_moles * DRY_AIR_MOLE_FRAC["N2"],
        "Ar": air_moles * DRY_AIR_MOLE_FRAC["Ar"],
    }
    return mixture(products, f"burned gas of C{carbon_atoms:g}H{hydrogen_atoms:g}O{oxygen_atoms:g}")


# ---- polynomial evaluation (no range check) -------------------------------------------------
# Each polynomial is evaluated with the coefficients of both ranges and the result chosen by the
# temperature: scalar arithmetic that XLA fuses into its neighbours (choosing between coefficient
# vectors first made a 7-element select per call, which it does not fuse: the crank-angle cylinder's
# step ran several times slower). A constant-cp gas has one range.
def _by_range(gas: IdealGas, t, polynomial):
    low = polynomial(gas.coefficients_low, t)
    if gas.constant_cp:
        return low
    return jnp.where(t < gas.t_mid_k, low, polynomial(gas.coefficients_high, t))


def _cp_polynomial(a, t):
    return a[..., 0] + t * (a[..., 1] + t * (a[..., 2] + t * (a[..., 3] + t * a[..., 4])))


def _h_polynomial(a, t):
    return (t * (a[..., 0] + t * (a[..., 1] / 2 + t * (a[..., 2] / 3 + t * (a[..., 3] / 4 + t * a[..., 4] / 5))))
            + a[..., 5])


def _s0_polynomial(a, t):
    return (a[..., 0] * jnp.log(t) + t * (a[..., 1] + t * (a[..., 2] / 2 + t * (a[..., 3] / 3 + t * a[..., 4] / 4)))
            + a[..., 6])


def _cp_over_r(gas, t):
    return _by_range(gas, t, _cp_polynomial)


def _h_over_r(gas, t):
    return _by_range(gas, t, _h_polynomial)


def _s0_over_r(gas, t):
    return _by_range(gas, t, _s0_polynomial)


def _in_range(gas: IdealGas, temperature_k, what: str = "temperature_k"):
    """NaN outside the polynomial's range; with concrete input, a ParameterError instead."""
    if not isinstance(temperature_k, jax.core.Tracer):
        values = np.asarray(temperature_k, dtype=float)
        bad = (values < gas.t_min_k) | (values > gas.t_max_k) | ~np.isfinite(values)
        if bad.any():
            raise ParameterError(Problem(what, float(values[bad].flat[0]),
                                         f"must lie in {gas.t_min_k:g}-{gas.t_max_k:g} K, the range of "
                                         f"the {gas.name} property polynomials"))
    t = jnp.asarray(temperature_k, dtype=float)
    return jnp.where((t >= gas.t_min_k) & (t <= gas.t_max_k), t, jnp.nan)


# ---- public properties ---------------------------------------------------------------------
def cp_j_kgk(gas: IdealGas, temperature_k):
    """Specific heat at constant pressure cp(T) (eq. 2.22), J/(kg·K)."""
    t = _in_range(gas, temperature_k)
    return gas.gas_constant_j_kgk * _cp_over_r(gas, t)


def cv_j_kgk(gas: IdealGas, temperature_k):
    """Specific heat at constant volume cv(T) = cp(T) - R (eq. 2.17, 2.27), J/(kg·K)."""
    return cp_j_kgk(gas, temperature_k) - gas.gas_constant_j_kgk


def heat_capacity_ratio(gas: IdealGas, temperature_k):
    """Adiabatic exponent κ(T) = cp/cv (eq. 2.28)."""
    cp = cp_j_kgk(gas, temperature_k)
    return cp / (cp - gas.gas_constant_j_kgk)


def enthalpy_j_kg(gas: IdealGas, temperature_k):
    """Specific enthalpy h(T) = ∫cp dT (eq. 2.8, 2.22), J/kg, NASA reference state."""
    t = _in_range(gas, temperature_k)
    return gas.gas_constant_j_kgk * _h_over_r(gas, t)


def internal_energy_j_kg(gas: IdealGas, temperature_k):
    """Specific internal energy u = h - R T (eq. 2.8 with pV = mRT, eq. 2.1), J/kg."""
    t = _in_range(gas, temperature_k)
    return gas.gas_constant_j_kgk * (_h_over_r(gas, t) - t)


def sensible_enthalpy_j_kg(gas: IdealGas, temperature_k):
    """h_s(T) = h(T) - h(T_ref), T_ref = :data:`REFERENCE_TEMPERATURE_K`: the enthalpy without heats of
    formation, the convention of a lower heating value (which is the reaction's heat at T_ref)."""
    return enthalpy_j_kg(gas, temperature_k) - gas.gas_constant_j_kgk * _h_over_r(gas, REFERENCE_TEMPERATURE_K)


def sensible_internal_energy_j_kg(gas: IdealGas, temperature_k):
    """u_s(T) = h_s(T) - R T, the internal energy on the scale of :func:`sensible_enthalpy_j_kg` (so
    that h = u + p v holds for the flows of an open system), J/kg."""
    t = _in_range(gas, temperature_k)
    return sensible_enthalpy_j_kg(gas, t) - gas.gas_constant_j_kgk * t


def entropy_j_kgk(gas: IdealGas, temperature_k, pressure_pa):
    """Specific entropy s(T, p) = s°(T) - R ln(p/p°), p° = 1 bar (eq. 2.48 with dq = dh - v dp), J/(kg·K)."""
    t = _in_range(gas, temperature_k)
    return gas.gas_constant_j_kgk * (_s0_over_r(gas, t) - jnp.log(pressure_pa / STANDARD_PRESSURE_PA))


# ---- ideal-gas law ---------------------------------------------------------------------------
def pressure_pa(gas: IdealGas, mass_kg, temperature_k, volume_m3):
    """p = m R T / V (eq. 2.1)."""
    return mass_kg * gas.gas_constant_j_kgk * temperature_k / volume_m3


def mass_kg(gas: IdealGas, pressure_pa, temperature_k, volume_m3):
    """m = p V / (R T) (eq. 2.1)."""
    return pressure_pa * volume_m3 / (gas.gas_constant_j_kgk * temperature_k)


def temperature_k(gas: IdealGas, mass_kg, pressure_pa, volume_m3):
    """T = p V / (m R) (eq. 2.1)."""
    return pressure_pa * volume_m3 / (mass_kg * gas.gas_constant_j_kgk)


# ---- isentropic end temperature (Newton, exact in one step for constant properties) ----------
#: Newton in ln T converges to round-off in 4 steps over 200-3500 K and volume ratios 1/50-50
#: (with constant cp the residual is linear in ln T and one step is exact); it is given this many
_NEWTON_STEPS = 16
#: and stops where its step and its residual's change are below this (relative and absolute): above
#: the 6e-9 jump of s°/R where the NASA fits meet (an end state there has no exact root); a step's
#: error is then far below it (Newton's error squares each step)
_NEWTON_TOLERANCE = 1e-8


def _isentropic(gas: IdealGas, temperature_k, log_ratio, given_volume: bool):
    """Solve ds = 0 (eq. 2.10) for the end temperature, by Newton's method in ln T (optimistix; its
    derivatives by the implicit-function theorem). NaN outside the gas's temperature range.

    Volume given: ∫cv/T dT = -R ln(V2/V1); pressure given: ∫cp/T dT = R ln(p2/p1).
    """
    import optimistix as optx

    t1 = _in_range(gas, temperature_k)
    c = 1.0 if given_volume else 0.0  # φ(T) = s°/R - c ln T has slope cp/R - c = (cv or cp)/R
    target = _s0_over_r(gas, t1) - c * jnp.log(t1) + (-log_ratio if given_volume else log_ratio)
    t_low, t_high = max(gas.t_min_k, 1e-6), min(gas.t_max_k, 1e7)

    def residual(log_t, wanted):
        t = jnp.clip(jnp.exp(log_t), t_low, t_high)
        return _s0_over_r(gas, t) - c * jnp.log(t) - wanted

    @jnp.vectorize  # each temperature its own scalar solve
    def solve(start, wanted):
        newton = optx.Newton(rtol=_NEWTON_TOLERANCE, atol=_NEWTON_TOLERANCE)
        found = optx.root_find(residual, newton, jnp.log(start), wanted, max_steps=_NEWTON_STEPS, throw=False)
        t2 = jnp.exp(found.value)
        return jnp.where((t2 >= gas.t_min_k) & (t2 <= gas.t_max_k) & (found.result == optx.RESULTS.successful),
                         t2, jnp.nan)
    return solve(t1, target)


def isentropic_temperature_for_volume_k(gas: IdealGas, temperature_k, volume_ratio):
    """T2 after an isentropic change to V2 = volume_ratio·V1; constant κ: T1 (V1/V2)^(κ-1) (eq. 2.58)."""
    return _isentropic(gas, temperature_k, jnp.log(volume_ratio), given_volume=True)


def isentropic_temperature_for_pressure_k(gas: IdealGas, temperature_k, pressure_ratio):
    """T2 after an isentropic change to p2 = pressure_ratio·p1; constant κ: T1 (p2/p1)^((κ-1)/κ)."""
    return _isentropic(gas, temperature_k, jnp.log(pressure_ratio), given_volume=False)


def isentropic_log_volume_ratio(gas: IdealGas, temperature_k, end_temperature_k):
    """ln(V2/V1) of an isentropic change from T1 to T2: -∫cv/T dT / R (closed form, no iteration)."""
    t1, t2 = _in_range(gas, temperature_k), _in_range(gas, end_temperature_k, "end_temperature_k")
    return -((_s0_over_r(gas, t2) - jnp.log(t2)) - (_s0_over_r(gas, t1) - jnp.log(t1)))
