"""Ideal cycles as a user runs them: parameter sets, evaluation, checks and tables.

``evaluate("otto", OttoParams(compression_ratio=11))`` builds the cycle from
:mod:`enginelab.physics.ideal_cycles` with constant properties (the book's air standard,
κ = 1.4) or with ``properties="temperature-dependent"`` (air with NASA cp(T)), and returns a
:class:`IdealCycle` with the state points, the process energies, the efficiency from the sum
of the processes and from the closed form, and the mean effective pressure.

``cycle_function(kind, properties)`` gives the pure, jit-compiled ``params -> (Cycle, η_closed)``
for batch work with ``jax.vmap``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from functools import cache

import jax
import jax.numpy as jnp
import numpy as np

from ..errors import ParameterError, Problem, SimulationError, unknown_choice
from ..physics import gas as g
from ..physics import ideal_cycles as ic
from ..physics.processes import GasState, path
from .cycle_params import (  # noqa: F401  (the parameter sets are part of this module's interface)
    SPECS,
    BraytonParams,
    BraytonRecuperatedParams,
    CarnotParams,
    CycleParams,
    DieselParams,
    OttoParams,
    SeiligerParams,
    SteamParams,
    StirlingParams,
)

PROPERTIES = ("constant", "temperature-dependent")


@dataclasses.dataclass(frozen=True)
class CycleKind:
    """One cycle: its parameters, its process chain and its closed-form efficiency."""

    name: str
    title: str
    params: type[CycleParams]
    build: Callable[[g.IdealGas, GasState, CycleParams], ic.Cycle]
    closed_form: Callable[[CycleParams], jax.Array]
    equation: str


def _kind(name: str, build, closed_form) -> CycleKind:
    spec = SPECS[name]
    return CycleKind(name, spec.title, spec.params, build, closed_form, spec.equation)


KINDS: dict[str, CycleKind] = {k.name: k for k in (
    _kind("carnot", lambda gas, s, p: ic.carnot_cycle(gas, s, p.t_hot_k, p.isothermal_ratio),
          lambda p: ic.carnot_efficiency(p.t_hot_k, p.initial_temperature_k)),
    _kind("otto", lambda gas, s, p: ic.otto_cycle(gas, s, p.compression_ratio, p.pressure_ratio),
          lambda p: ic.otto_efficiency(p.compression_ratio, p.heat_capacity_ratio)),
    _kind("diesel", lambda gas, s, p: ic.diesel_cycle(gas, s, p.compression_ratio, p.cutoff_ratio),
          lambda p: ic.diesel_efficiency(p.compression_ratio, p.cutoff_ratio, p.heat_capacity_ratio)),
    _kind("seiliger", lambda gas, s, p: ic.seiliger_cycle(gas, s, p.compression_ratio, p.pressure_ratio,
                                                          p.cutoff_ratio),
          lambda p: ic.seiliger_efficiency(p.compression_ratio, p.pressure_ratio, p.cutoff_ratio,
                                           p.heat_capacity_ratio)),
    _kind("brayton", lambda gas, s, p: ic.brayton_cycle(gas, s, p.pressure_ratio, p.t_hot_k),
          lambda p: ic.brayton_efficiency(p.pressure_ratio, p.heat_capacity_ratio)),
    _kind("brayton-recuperated", lambda gas, s, p: ic.brayton_recuperated_cycle(gas, s, p.pressure_ratio, p.t_hot_k),
          lambda p: ic.brayton_recuperated_efficiency(p.pressure_ratio, p.t_hot_k, p.initial_temperature_k,
                                                      p.heat_capacity_ratio)),
    _kind("stirling", lambda gas, s, p: ic.stirling_cycle(gas, s, p.compression_ratio, p.t_hot_k),
          lambda p: ic.stirling_efficiency(p.t_hot_k, p.initial_temperature_k)),
    _kind("steam", lambda gas, s, p: ic.steam_cycle(gas, s, p.compression_ratio, p.cutoff_ratio, p.pressure_ratio),
          lambda p: ic.steam_efficiency(p.compression_ratio, p.cutoff_ratio, p.pressure_ratio,
                                        p.heat_capacity_ratio)),
)}


def kind(name: str) -> CycleKind:
    """The cycle called ``name``; an unknown name raises ParameterError with a did-you-mean."""
    if name not in KINDS:
        raise ParameterError(unknown_choice("cycle", name, list(KINDS)))
    return KINDS[name]


def _gas(properties: str, params: CycleParams) -> g.IdealGas:
    if properties == "constant":
        return g.constant_property_gas(params.heat_capacity_ratio, params.gas_constant_j_kgk)
    if properties == "temperature-dependent":
        return g.air()
    raise ParameterError(unknown_choice("properties", properties, list(PROPERTIES)))


@cache
def cycle_function(name: str, properties: str = "constant") -> Callable:
    """Compiled pure function ``params -> (Cycle, closed-form η)`` for one cycle and gas model."""
    spec = kind(name)
    _gas(properties, spec.params())  # validates ``properties``

    def run(params: CycleParams):
        gas = _gas(properties, params)
        initial = GasState(params.initial_pressure_pa, params.initial_volume_m3, params.initial_temperature_k)
        return spec.build(gas, initial, params), spec.closed_form(params)
    return jax.jit(run)


@dataclasses.dataclass(frozen=True)
class IdealCycle:
    """One evaluated ideal cycle with its inputs (its state points and processes, not a run over
    time: the thermodynamic cycle in closed form); the arrays are numpy."""

    kind: CycleKind
    params: CycleParams
    properties: str
    cycle: ic.Cycle
    closed_form_eff: float

    @property
    def thermal_eff(self) -> float:
        return float(self.cycle.thermal_eff)

    @property
    def gas(self) -> g.IdealGas:
        return _gas(self.properties, self.params)

    def paths(self, points: int = 60) -> list[dict[str, np.ndarray]]:
        """p, V, T and s (relative to the initial state) along every process, for plots."""
        gas, c, p = self.gas, self.cycle, self.params
        s_ref = g.entropy_j_kgk(gas, p.initial_temperature_k, p.initial_pressure_pa)
        states = [GasState(*(getattr(c, a)[i] for a in ("pressure_pa", "volume_m3", "temperature_k")))
                  for i in range(len(c.state_names))]
        index = {name: i for i, name in enumerate(c.state_names)}
        out = []
        for name, process_kind in zip(c.process_names, c.process_kinds):
            a, b = name.split("→")
            line = path(gas, process_kind, states[index[a]], states[index[b]], points)
            out.append({"pressure_pa": np.asarray(line.pressure_pa), "volume_m3": np.asarray(line.volume_m3),
                        "temperature_k": np.asarray(line.temperature_k),
                        "entropy_j_kgk": np.asarray(g.entropy_j_kgk(gas, line.temperature_k, line.pressure_pa)
                                                    - s_ref)})
        return out

    def summary(self) -> dict[str, float]:
        """Scalar results in SI units."""
        c = self.cycle
        return {"thermal_eff": self.thermal_eff, "closed_form_eff": self.closed_form_eff,
                "net_work_j": float(c.net_work_j), "heat_input_j": float(c.heat_input_j),
                "mean_effective_pressure_pa": float(c.mean_effective_pressure_pa),
                "mass_kg": float(c.mass_kg), "closure_ratio": float(c.closure_ratio)}

    def tables(self) -> dict[str, tuple[list[str], list[list]]]:
        """The states, the processes and the summary as (header, rows), in the units of a table
        (bar, cm³)."""
        c, s = self.cycle, self.summary()
        states = [[name, p / 1e5, v * 1e6, t, entropy] for name, p, v, t, entropy in
                  zip(c.state_names, c.pressure_pa, c.volume_m3, c.temperature_k, c.entropy_j_kgk)]
        processes = [[name, kind + (" (regenerator)" if regen else ""), w, q, du, dh, ds]
                     for name, kind, regen, w, q, du, dh, ds in
                     zip(c.process_names, c.process_kinds, c.regenerated, c.work_j, c.heat_j,
                         c.internal_energy_change_j, c.enthalpy_change_j, c.entropy_change_j_k)]
        summary = [["η_th from the processes", s["thermal_eff"]],
                   [f"η_th closed form (eq. {self.kind.equation}, κ = {self.params.heat_capacity_ratio:g})",
                    s["closed_form_eff"]],
                   ["net work W [J]", s["net_work_j"]], ["heat input Q_in [J]", s["heat_input_j"]],
                   ["mean effective pressure [bar]", s["mean_effective_pressure_pa"] / 1e5],
                   ["gas mass [g]", s["mass_kg"] * 1e3]]
        return {"states": (["state", "p [bar]", "V [cm³]", "T [K]", "s − s₀ [J/(kg·K)]"], states),
                "processes": (["process", "kind", "W [J]", "Q [J]", "ΔU [J]", "ΔH [J]", "ΔS [J/K]"], processes),
                "summary": (["quantity", "value"], summary)}

    def to_record(self) -> dict:
        """Everything about the cycle in SI units, for JSON."""
        c = self.cycle
        return {"cycle": self.kind.name, "properties": self.properties,
                "params": {k: float(v) for k, v in self.params.to_dict().items()},
                "states": {name: {"pressure_pa": float(p), "volume_m3": float(v), "temperature_k": float(t),
                                  "entropy_j_kgk": float(s)}
                           for name, p, v, t, s in zip(c.state_names, c.pressure_pa, c.volume_m3,
                                                       c.temperature_k, c.entropy_j_kgk)},
                "processes": {name: {"kind": kind, "regenerated": bool(regen), "work_j": float(w), "heat_j": float(q),
                                     "internal_energy_change_j": float(du), "enthalpy_change_j": float(dh),
                                     "entropy_change_j_k": float(ds)}
                              for name, kind, regen, w, q, du, dh, ds in
                              zip(c.process_names, c.process_kinds, c.regenerated, c.work_j, c.heat_j,
                                  c.internal_energy_change_j, c.enthalpy_change_j, c.entropy_change_j_k)},
                "summary": self.summary()}


def evaluate(name: str, params: CycleParams | None = None, properties: str = "constant") -> IdealCycle:
    """Evaluate one ideal cycle and check the result.

    Raises ParameterError for bad inputs or a cycle that leaves the range of the gas
    properties, SimulationError if a quantity comes out non-finite.
    """
    spec = kind(name)
    params = spec.params() if params is None else params
    if not isinstance(params, spec.params):
        raise ParameterError(Problem("params", type(params).__name__, f"must be {spec.params.__name__}"))
    arrays = [Problem(name, f"an array of shape {np.shape(value)}", "must be a number in evaluate (for many "
                      "values: jax.vmap(cycle_function(kind)))") for name, value in params.to_dict().items()
              if np.ndim(value) > 0]
    if arrays:
        raise ParameterError(arrays)
    cycle, closed = jax.tree.map(np.asarray, cycle_function(name, properties)(params))
    gas = _gas(properties, params)
    for state, t in zip(cycle.state_names, cycle.temperature_k):
        # a temperature that overflowed is outside a finite range too (a gas without one: SimulationError below)
        if not gas.t_min_k <= t <= gas.t_max_k and (np.isfinite(t) or np.isfinite(gas.t_max_k)):
            raise ParameterError(Problem(f"state {state} temperature_k", float(t),
                                         f"outside {gas.t_min_k:g}-{gas.t_max_k:g} K, the range of the "
                                         f"{gas.name} properties; change the cycle parameters or use "
                                         "constant properties"))
    for where, names, fields in (("state", cycle.state_names, ("pressure_pa", "volume_m3", "temperature_k")),
                                 ("process", cycle.process_names, ("work_j", "heat_j"))):
        for field in fields:
            finite = np.isfinite(getattr(cycle, field))
            if not finite.all():
                raise SimulationError(field, f"{where} {names[int(np.argmin(finite))]}", "is not finite")
    return IdealCycle(spec, params, properties, cycle, float(closed))


def efficiency_curves(compression_ratio: np.ndarray, heat_capacity_ratio: float = 1.4,
                      cutoff_ratios=(1.5, 2.0, 3.0), pressure_ratios=(1.5,)) -> dict[str, np.ndarray]:
    """η(ε) of Otto (eq. 2.71), Diesel at each ρ (2.73) and Seiliger at each χ, ρ (2.75): Figure 2.13."""
    eps = jnp.asarray(compression_ratio, float)
    curves = {"Otto": ic.otto_efficiency(eps, heat_capacity_ratio)}
    for rho in cutoff_ratios:
        curves[f"Diesel ρ={rho:g}"] = ic.diesel_efficiency(eps, rho, heat_capacity_ratio)
    for chi in pressure_ratios:
        for rho in cutoff_ratios:
            curves[f"Seiliger χ={chi:g} ρ={rho:g}"] = ic.seiliger_efficiency(eps, chi, rho, heat_capacity_ratio)
    return {k: np.asarray(v) for k, v in curves.items()}
