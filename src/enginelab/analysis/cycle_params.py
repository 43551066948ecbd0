"""The ideal cycles' parameter sets and names, without their physics (no JAX import: the command
line builds its help from them). :mod:`enginelab.analysis.cycles` evaluates them."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import Problem
from ..params import Params, param, problems_where


class CycleParams(Params):
    """State at the start of compression and the air-standard gas."""

    initial_pressure_pa: float = param(1.0e5, doc="pressure at the start of compression", gt=0.0)
    initial_temperature_k: float = param(300.0, doc="temperature at the start of compression (the cold side)", gt=0.0)
    initial_volume_m3: float = param(5.0e-4, doc="volume at the start of compression", gt=0.0)
    heat_capacity_ratio: float = param(1.4, doc="κ = cp/cv of the constant-property gas and of the closed forms",
                                       gt=1.0, le=1.7)
    gas_constant_j_kgk: float = param(287.05, doc="specific gas constant R of the constant-property gas", gt=0.0)


class TwoIsothermParams(CycleParams):
    """Cycles between a cold isotherm at the initial temperature and a hot one at ``t_hot_k``."""

    t_hot_k: float = param(1500.0, doc="temperature of the hot isotherm", gt=0.0)

    def check(self):
        return _hotter(self.t_hot_k, self.initial_temperature_k)


class CarnotParams(TwoIsothermParams):
    """Carnot cycle, Figure 2.9."""

    isothermal_ratio: float = param(2.0, doc="volume ratio V2/V1 of the isothermal expansion", gt=1.0)


class OttoParams(CycleParams):
    """Otto (SI) cycle, Figure 2.10."""

    compression_ratio: float = param(10.0, doc="ε = V1/V2 (eq. 2.69)", gt=1.0)
    pressure_ratio: float = param(3.0, doc="χ = p3/p2 of the isochoric heat input", gt=1.0)


class DieselParams(CycleParams):
    """Diesel cycle, Figure 2.11."""

    compression_ratio: float = param(18.0, doc="ε = V1/V2", gt=1.0)
    cutoff_ratio: float = param(2.0, doc="injection ratio ρ = V3/V2 (eq. 2.72)", gt=1.0)


class SeiligerParams(CycleParams):
    """Seiliger (dual) cycle, Figure 2.12; ρ = 1 gives Otto, χ = 1 Diesel."""

    compression_ratio: float = param(16.0, doc="ε = V1/V2", gt=1.0)
    pressure_ratio: float = param(1.5, doc="χ = p3/p2 of the isochoric part (eq. 2.74)", ge=1.0)
    cutoff_ratio: float = param(1.5, doc="ρ = V3'/V3 of the isobaric part", ge=1.0)

    def check(self):
        no_heat = (np.asarray(self.pressure_ratio) == 1.0) & (np.asarray(self.cutoff_ratio) == 1.0)
        return problems_where("pressure_ratio", self.pressure_ratio, no_heat,
                              "pressure_ratio and cutoff_ratio cannot both be 1 (no heat input)")


class BraytonParams(CycleParams):
    """Brayton / Joule gas-turbine cycle, Figure 2.17."""

    pressure_ratio: float = param(10.0, doc="π = p2/p1 of the compressor", gt=1.0)
    t_hot_k: float = param(1400.0, doc="turbine inlet temperature ϑ3", gt=0.0)

    def compressor_outlet_temperature_k(self) -> float:
        """ϑ2 = ϑ1 π^((κ-1)/κ) for the constant-κ gas."""
        k = np.asarray(self.heat_capacity_ratio)
        return np.asarray(self.initial_temperature_k) * np.asarray(self.pressure_ratio) ** ((k - 1.0) / k)

    def check(self):
        """The turbine inlet must be hotter than the compressor outlet: π below the ratio that
        compresses ϑ1 to t_hot_k, π_max = (t_hot/ϑ1)^(κ/(κ-1)). A π above it is named (with the
        limit that the turbine inlet sets) unless t_hot_k is not even above ϑ1."""
        if problems := _hotter(self.t_hot_k, self.initial_temperature_k):
            return problems
        k = np.asarray(self.heat_capacity_ratio)
        limit = (np.asarray(self.t_hot_k) / np.asarray(self.initial_temperature_k)) ** (k / (k - 1.0))
        return problems_where("pressure_ratio", self.pressure_ratio, np.asarray(self.pressure_ratio) >= limit,
                              "must be < {limit:.4g}, the π that compresses initial_temperature_k to t_hot_k "
                              "(the turbine inlet)", limit)


class BraytonRecuperatedParams(BraytonParams):
    """Brayton cycle with complete recuperation, Figure 2.18."""

    pressure_ratio: float = param(4.0, doc="π = p2/p1 of the compressor", gt=1.0)

    def check(self):
        # complete recuperation needs ϑ4 ≥ ϑ2, i.e. ϑ3 ≥ ϑ2²/ϑ1
        t2 = self.compressor_outlet_temperature_k()
        needed = t2 * t2 / np.asarray(self.initial_temperature_k)
        return problems_where("t_hot_k", self.t_hot_k, np.asarray(self.t_hot_k) < needed,
                              "must be ≥ {limit:.1f} K so that the turbine outlet is hotter than the compressor "
                              "outlet and the recuperator can work; or lower pressure_ratio", needed)


class StirlingParams(TwoIsothermParams):
    """Stirling cycle with ideal regenerator, Figure 2.20."""

    t_hot_k: float = param(900.0, doc="heater temperature ϑ3 = ϑ4", gt=0.0)
    compression_ratio: float = param(3.0, doc="ε = V1/V2 of the isothermal compression", gt=1.0)


class SteamParams(CycleParams):
    """The book's ideal-gas steam-engine cycle, Figure 2.23."""

    compression_ratio: float = param(3.0, doc="ε = V3/V1, largest over smallest volume", gt=1.0)
    cutoff_ratio: float = param(2.0, doc="ρ = V2/V1 = V3/V4, admission and compression ratio", gt=1.0)
    pressure_ratio: float = param(10.0, doc="χ = p1'/p1 of the steam admission", gt=1.0)

    def check(self):
        return problems_where("cutoff_ratio", self.cutoff_ratio,
                              np.asarray(self.cutoff_ratio) >= np.asarray(self.compression_ratio),
                              "must be < compression_ratio = {limit:g}", self.compression_ratio)


def _hotter(t_hot_k, t_cold_k, what: str = "initial_temperature_k") -> list[Problem]:
    return problems_where("t_hot_k", t_hot_k, np.asarray(t_hot_k) <= np.asarray(t_cold_k),
                          f"must be > {{limit:.1f}} K ({what})", t_cold_k)


@dataclasses.dataclass(frozen=True)
class CycleSpec:
    """A cycle's name, title, parameter set and the equation of its closed-form efficiency
    (Kiencke & Nielsen ch. 2)."""

    name: str
    title: str
    params: type[CycleParams]
    equation: str


SPECS: dict[str, CycleSpec] = {s.name: s for s in (
    CycleSpec("carnot", "Carnot", CarnotParams, "2.63"),
    CycleSpec("otto", "Otto (SI)", OttoParams, "2.71"),
    CycleSpec("diesel", "Diesel", DieselParams, "2.73"),
    CycleSpec("seiliger", "Seiliger (dual)", SeiligerParams, "2.75"),
    CycleSpec("brayton", "Brayton / Joule", BraytonParams, "2.79"),
    CycleSpec("brayton-recuperated", "Brayton with complete recuperation", BraytonRecuperatedParams, "2.82"),
    CycleSpec("stirling", "Stirling with regenerator", StirlingParams, "2.83"),
    CycleSpec("steam", "Steam engine (ideal gas)", SteamParams, "2.86 (derived)"),
)}
