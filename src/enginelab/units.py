"""Unit-suffix vocabulary and conversions at the edges.

Inside enginelab every quantity is SI and every dimensional name ends in one of the
suffixes of :data:`SUFFIXES` (``volume_m3``, ``speed_rad_s``). Dimensionless names end
in ``_ratio``, ``_frac``, ``_eff`` or ``_count`` (a number of things, such as cylinders).
Engineering units (rpm, degrees, bar, kW, g/kWh) appear only in files, the CLI, tables and
plots; the helpers below convert them.
"""

from __future__ import annotations

import functools
import math
import re

#: Suffix -> SI unit, the closed vocabulary of dimensional names.
SUFFIXES: dict[str, str] = {
    "pa": "Pa",
    "k": "K",
    "m": "m",
    "m2": "m²",
    "m3": "m³",
    "kg": "kg",
    "s": "s",
    "rad": "rad",
    "rad_s": "rad/s",
    "rad_s2": "rad/s²",
    "m_s": "m/s",
    "m_s2": "m/s²",
    "n": "N",
    "nm": "N·m",
    "w": "W",
    "j": "J",
    "j_k": "J/K",
    "kg_s": "kg/s",
    "j_kg": "J/kg",
    "j_kgk": "J/(kg·K)",
    "kg_m2": "kg·m²",
    "kg_m3": "kg/m³",
    "w_m3": "W/m³",
    "j_m3": "J/m³",
    "kg_mol": "kg/mol",
    "kg_j": "kg/J",
    "s_rad": "s/rad",
    "nm_s": "N·m·s",
    "nm_s2": "N·m·s²",
    "nm_rad": "N·m/rad",
    "m2_rad": "m²/rad",
    "j_rad": "J/rad",
    "kg_rad": "kg/rad",
    "pa_rad": "Pa/rad",
    "per_rad": "1/rad",
    "w_m2k": "W/(m²·K)",
    "kg_k": "kg·K",
    "v": "V",
    "per_s": "1/s",
    "n_s_m": "N·s/m",
}

#: Suffixes of dimensionless names.
DIMENSIONLESS_SUFFIXES: tuple[str, ...] = ("ratio", "frac", "eff", "count")

#: Molar gas constant R_u, J/(mol·K) (CODATA 2018, exact in the 2019 SI).
MOLAR_GAS_CONSTANT_J_MOLK = 8.314462618

#: Standard reference pressure of thermochemical tables, Pa (NASA TM-4513: 1 bar).
STANDARD_PRESSURE_PA = 1.0e5

#: US customary units (exact by definition: the international yard and pound of 1959, standard
#: gravity for the pound-force, 550 ft·lbf/s for the mechanical horsepower), for reports such as
#: NRC ME-240 that give their data in them.
INCH_M = 0.0254
FOOT_M = 12 * INCH_M
POUND_MASS_KG = 0.45359237
POUND_FORCE_N = POUND_MASS_KG * 9.80665
PSI_PA = POUND_FORCE_N / INCH_M**2
HORSEPOWER_W = 550 * FOOT_M * POUND_FORCE_N

_BAR_PA = 1.0e5
_RPM_RAD_S = 2.0 * math.pi / 60.0
_CELSIUS_OFFSET_K = 273.15


def unit_of(name: str) -> str:
    """SI unit of a unit-suffixed name: ``unit_of("volume_m3") == "m³"``, ``"1"`` if dimensionless.

    Raises ``ValueError`` when the name carries no known suffix.
    """
    for suffix in sorted(SUFFIXES, key=len, reverse=True):
        if name.endswith("_" + suffix):
            return SUFFIXES[suffix]
    if name.endswith(tuple("_" + s for s in DIMENSIONLESS_SUFFIXES)):
        return "1"
    raise ValueError(f"name {name!r} has no unit suffix; expected one of {sorted(SUFFIXES)} "
                     f"or {list(DIMENSIONLESS_SUFFIXES)}")


def bar_to_pa(bar: float) -> float:
    return bar * _BAR_PA


def pa_to_bar(pa: float) -> float:
    return pa / _BAR_PA


def rpm_to_rad_s(rpm: float) -> float:
    return rpm * _RPM_RAD_S


def rad_s_to_rpm(rad_s: float) -> float:
    return rad_s / _RPM_RAD_S


def celsius_to_k(celsius: float) -> float:
    return celsius + _CELSIUS_OFFSET_K


def deg_to_rad(deg: float) -> float:
    return deg * (math.pi / 180.0)


def rad_to_deg(rad: float) -> float:
    return rad * (180.0 / math.pi)


def w_to_kw(watts: float) -> float:
    return watts / 1.0e3


def kg_s_to_g_s(kg_per_s: float) -> float:
    return kg_per_s * 1.0e3


def kg_j_to_g_kwh(kg_per_joule: float) -> float:
    """Specific fuel consumption from kg/J to g/kWh."""
    return kg_per_joule * 3.6e9


_NUMBER_THEN_UNIT = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")
_POWER_DIGIT = re.compile(r"(?<=[A-Za-z])([23])\b")  # m3, cm3, m2: a unit to a power


@functools.cache
def _registry():
    """pint's unit registry (its definitions of the SI prefixes and engineering units), made once
    per process from pint's cache of parsed definitions where it can keep one."""
    import pint

    from .cache import units_cache_dir

    folder = units_cache_dir()
    if folder is not None:
        try:
            return pint.UnitRegistry(cache_folder=folder)
        except OSError:  # a cache folder that cannot be written: parse the definitions each time
            pass
    return pint.UnitRegistry()


def _pint_expression(unit: str) -> str:
    """A unit as pint reads it: · for ×, ² and ³ and a trailing power digit (cm3) as powers, and
    the engineers' Nm as the newton-metre (pint would read a nautical mile)."""
    unit = re.sub(r"\bNm\b", "N*m", unit.replace("·", "*").replace("²", "**2").replace("³", "**3"))
    return _POWER_DIGIT.sub(r"**\1", unit)


def parse_quantity(text: str, si_unit: str) -> float:
    """Parse ``"1.2 bar"``, ``"25 degC"``, ``"500mbar"`` or a bare number into the SI value of
    ``si_unit`` (a unit of :data:`SUFFIXES`, or "1"). The units are pint's, so that prefixes keep
    their case (``mL`` is millilitres, ``ML`` megalitres). A bare number is taken to be in SI
    already. Raises ``ValueError`` naming the text and what is wrong with it."""
    try:
        return float(text)
    except ValueError:
        pass
    match = _NUMBER_THEN_UNIT.fullmatch(text)
    if match is None or not match.group(2):
        raise ValueError(f"{text!r} is not a number, or a number and its unit")
    import pint

    registry = _registry()
    number, unit = float(match.group(1)), match.group(2)
    try:
        quantity = registry.Quantity(number, _pint_expression(unit))
        value = quantity.to("dimensionless" if si_unit == "1" else _pint_expression(si_unit)).magnitude
    except pint.errors.UndefinedUnitError:
        raise ValueError(f"unit {unit!r} of {text!r} is unknown (units are case-sensitive: mbar, kPa, "
                         "MPa, mL, L, rpm, deg, degC, ms)") from None
    except pint.errors.DimensionalityError:
        raise ValueError(f"{text!r} is not a quantity of {si_unit}") from None
    except (pint.errors.PintError, ValueError, SyntaxError, TypeError, AttributeError) as exc:
        raise ValueError(f"unit {unit!r} of {text!r} cannot be read: {exc}") from None
    return _without_conversion_noise(float(value))


def _without_conversion_noise(value: float) -> float:
    """The shortest decimal within 1 ulp of ``value``: 2 L is 0.002 m³, not the 0.0020000000000000005
    that pint's conversion factors round to; a value with more digits is kept as it is."""
    for digits in (15, 16):
        rounded = float(f"{value:.{digits}g}")
        if abs(rounded - value) <= math.ulp(value):
            return rounded
    return value
