"""Unit-suffix vocabulary and conversions at the edges.

Inside enginelab every quantity is SI and every dimensional name ends in one of the
suffixes of :data:`SUFFIXES` (``volume_m3``, ``speed_rad_s``). Dimensionless names end
in ``_ratio``, ``_frac``, ``_eff`` or ``_count`` (a number of things, such as cylinders).
Engineering units (rpm, degrees, bar, kW, g/kWh) appear only in files, the CLI, tables and
plots; the helpers below convert them.
"""

from __future__ import annotations

import math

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
    "m2_rad": "m²/rad",
    "v": "V",
}

#: Suffixes of dimensionless names.
DIMENSIONLESS_SUFFIXES: tuple[str, ...] = ("ratio", "frac", "eff", "count")

#: Molar gas constant R_u, J/(mol·K) (CODATA 2018, exact in the 2019 SI).
MOLAR_GAS_CONSTANT_J_MOLK = 8.314462618

#: Standard reference pressure of thermochemical tables, Pa (NASA TM-4513: 1 bar).
STANDARD_PRESSURE_PA = 1.0e5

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


# Engineering units accepted in files and on the command line: token -> (SI unit, factor, offset),
# SI value = factor * value + offset.
_EDGE_UNITS: dict[str, tuple[str, float, float]] = {
    "pa": ("Pa", 1.0, 0.0), "kpa": ("Pa", 1.0e3, 0.0), "mpa": ("Pa", 1.0e6, 0.0),
    "bar": ("Pa", _BAR_PA, 0.0), "mbar": ("Pa", 100.0, 0.0),
    "k": ("K", 1.0, 0.0), "degc": ("K", 1.0, _CELSIUS_OFFSET_K), "°c": ("K", 1.0, _CELSIUS_OFFSET_K),
    "m": ("m", 1.0, 0.0), "cm": ("m", 1.0e-2, 0.0), "mm": ("m", 1.0e-3, 0.0),
    "m3": ("m³", 1.0, 0.0), "dm3": ("m³", 1.0e-3, 0.0), "l": ("m³", 1.0e-3, 0.0),
    "cm3": ("m³", 1.0e-6, 0.0), "cc": ("m³", 1.0e-6, 0.0),
    "rpm": ("rad/s", _RPM_RAD_S, 0.0), "rad/s": ("rad/s", 1.0, 0.0),
    "deg": ("rad", math.pi / 180.0, 0.0), "rad": ("rad", 1.0, 0.0),
    "w": ("W", 1.0, 0.0), "kw": ("W", 1.0e3, 0.0),
    "j": ("J", 1.0, 0.0), "kj": ("J", 1.0e3, 0.0),
    "kg": ("kg", 1.0, 0.0), "g": ("kg", 1.0e-3, 0.0), "s": ("s", 1.0, 0.0), "ms": ("s", 1.0e-3, 0.0),
    "v": ("V", 1.0, 0.0),
}


def parse_quantity(text: str, si_unit: str) -> float:
    """Parse ``"1.2 bar"``, ``"25 degC"`` or a bare number into the SI value of unit ``si_unit``.

    A bare number is taken to be in SI already. Raises ``ValueError`` naming the text and the
    units accepted for ``si_unit``.
    """
    parts = text.strip().split(maxsplit=1)
    try:
        number = float(parts[0])
    except (ValueError, IndexError):
        raise ValueError(f"{text!r} is not a number") from None
    if len(parts) == 1:
        return number
    target, factor, offset = _EDGE_UNITS.get(parts[1].strip().lower(), (None, 0.0, 0.0))
    if target != si_unit:
        accepted = sorted(k for k, v in _EDGE_UNITS.items() if v[0] == si_unit)
        raise ValueError(f"unit {parts[1]!r} of {text!r} is not a unit of {si_unit}; "
                         f"accepted: {', '.join(accepted) or 'a bare number'}")
    return factor * number + offset
