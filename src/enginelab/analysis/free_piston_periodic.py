"""The free-piston gasifier's periodic running found directly: the core's shooting
(:func:`enginelab.core.periodic.periodic_steady_state`) on the cycle-to-cycle map from one inner
dead point (IDP), just after the burn there begins, to the next; its Floquet multipliers, and its
derivatives with respect to the parameters by the implicit-function theorem (forward-mode AD through
the shooting).

Model II's x_d5 follows the previous IDP exactly here: the dead band of the settling runs (ME-240
§3.1.2, there against hunting) would make every IDP within it a periodic running, so the shooting
sets it to zero.
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp
import numpy as np

from ..components import free_piston as fp
from ..core.periodic import Trim, cycle_map, periodic_steady_state
from ..core.results import Result
from ..core.simulation import diverged

#: the states that carry over from one cycle to the next: position, the receiver, the charge trapped
#: on the way in (blown down on the way out), and the anchors of the burn and the compressor at IDP
UNKNOWNS = tuple(f"piston.{name}" for name in (
    "position_m", "receiver_mass_kg", "receiver_energy_j", "anchor_pressure_pa", "anchor_volume_m3", "event_volume_m3",
    "compressor_anchor_pressure_pa", "compressor_anchor_volume_m3", "idp_reference_m", "next_heat_volume_m3",
    "heat_j", "cylinder_energy_j", "trapped_kg", "cycle_peak_pressure_pa"))


def section_of(run: Result) -> dict:
    """Every state at the end of a run (an IDP, the next cycle begun), by dotted name: the pistons
    at rest there, the cycle's clocks at zero."""
    states = {f"piston.{name}": np.asarray(value, float) for name, value in fp.end_state(run).items()}
    # float64 throughout (not weakly typed), as the shooting's own states are: one compiled program
    return {**states, **{f"piston.{name}": np.zeros(()) for name in ("speed_m_s", "cycle_start_s",
                                                                     "last_dead_point_s")}}


@dataclasses.dataclass(frozen=True)
class DeliveryTarget:
    """ME-240 Table 2's running conditions other than constant fuel per cycle: the fuel is trimmed
    until the receiver's cycle-mean pressure is ``value`` (kind "pressure", in Pa: constant delivery
    pressure) or ``value`` × ambient (kind "ratio": constant delivery pressure ratio)."""

    kind: str
    value: float

    def pressure_pa(self, p: fp.FreePistonParams) -> float:
        return self.value * p.ambient_pressure_pa if self.kind == "ratio" else self.value


def with_changes(p: fp.FreePistonParams, names: tuple[str, ...], changes):
    """``p`` with each parameter of ``names`` times (1 + its change)."""
    return p.replace(**{name: getattr(p, name) * (1.0 + changes[i]) for i, name in enumerate(names)})


def _scale(section: dict, p: fp.FreePistonParams) -> dict:
    """The unknowns' sizes: their values at the guess, the heat left at IDP (often none) on the
    scale of the fuel's heat."""
    return {**{name: jnp.abs(section[name]) for name in UNKNOWNS}, "piston.heat_j": fp.fuel_heat_j(p)}


def _record(result) -> dict:
    """The cycle's record, latched at the IDP that ends it."""
    return {name: result[f"piston.last_{name}"][-1] for name in fp.RECORD}


def _shooting_params(p: fp.FreePistonParams) -> dict:
    return {"piston": p.replace(timing_dead_band_m=0.0)}


def _fuel_trim(target_pa) -> Trim:
    """The fuel per cycle trimmed until the receiver's cycle-mean pressure is ``target_pa``."""
    def apply(params, inputs, factor):
        piston = params["piston"]
        return {"piston": piston.replace(fuel_per_cycle_kg=factor * piston.fuel_per_cycle_kg)}, inputs

    def residual(params, result):
        return fp.cycle_figures(params["piston"], _record(result))["receiver_pressure_pa"] / target_pa - 1.0
    return Trim(apply, residual)


@functools.cache
def _solver(model: fp.FreePistonModel, trimmed: bool):
    """The shooting, the cycle's figures and the map's Jacobian there, compiled once for any
    parameters, start and target."""
    simulation = fp.simulation(model, 1, forward_mode=True)

    def solve(p, start, scale, target_pa):
        params = _shooting_params(p)
        trim = _fuel_trim(target_pa) if trimmed else None
        found = periodic_steady_state(simulation, UNKNOWNS, params, start, scale=scale, trim=trim)
        params = params if trim is None else trim.apply(params, None, found.trimmed)[0]
        vector = jnp.stack([found.start[name] for name in UNKNOWNS])
        jacobian, result = jax.jacfwd(cycle_map(simulation, UNKNOWNS, params, found.start), has_aux=True)(vector)
        return found, fp.cycle_figures(params["piston"], _record(result)), jacobian
    return jax.jit(solve)


@functools.cache
def _figure_derivatives(model: fp.FreePistonModel, names: tuple[str, ...]):
    """d figures / d relative changes of ``names``, through the shooting (compiled once)."""
    simulation = fp.simulation(model, 1, forward_mode=True)

    def figures(changes, p, start, scale):
        params = _shooting_params(with_changes(p, names, changes))
        found = periodic_steady_state(simulation, UNKNOWNS, params, start, scale=scale)
        _, result = cycle_map(simulation, UNKNOWNS, params, found.start)(
            jnp.stack([found.start[name] for name in UNKNOWNS]))
        return fp.cycle_figures(params["piston"], _record(result))
    return jax.jit(jax.jacfwd(figures))


@dataclasses.dataclass(frozen=True)
class PeriodicRunning:
    """The periodic running: its figures (:func:`~enginelab.components.free_piston.cycle_figures`),
    the fuel per cycle it needed, the Floquet multipliers of the cycle-to-cycle map at that fuel,
    whether the shooting converged, and the states at its IDP (every state, by dotted name)."""

    figures: dict
    fuel_per_cycle_kg: float
    multipliers: np.ndarray
    converged: bool
    start: dict

    @property
    def settling_cycles(self) -> float:
        """Cycles for a disturbance to shrink a thousandfold, from the largest multiplier."""
        largest = float(np.max(np.abs(self.multipliers)))
        return float(np.log(1e-3) / np.log(largest)) if largest < 1.0 else float("inf")


def periodic_running(run: Result, target: DeliveryTarget | None = None,
                     params: fp.FreePistonParams | None = None, near: PeriodicRunning | None = None) -> PeriodicRunning:
    """The periodic running near the end of ``run`` (its guess, or ``near``'s running), by the
    core's shooting; with ``target``, at the fuel per cycle that meets it; with ``params``, of those
    parameters instead of the run's. A guess whose cycle diverges is reported as not converged."""
    run_params, model = fp.made_by(run)
    params = run_params if params is None else params
    section = section_of(run)
    start = section if near is None else near.start
    if target is not None and near is not None:  # the neighbour's fuel is the trim's guess
        params = params.replace(fuel_per_cycle_kg=near.fuel_per_cycle_kg)
    target_pa = 0.0 if target is None else target.pressure_pa(params)
    try:
        found, figures, jacobian = _solver(model, target is not None)(
            fp.as_arrays(params), start, _scale(section, run_params), target_pa)
    except (ValueError, RuntimeError) as error:  # the core's traced run raises where a cycle from the guess diverges
        if not diverged(error):
            raise
        return PeriodicRunning(dict.fromkeys(fp.cycle_figures(params, dict.fromkeys(fp.RECORD, 1.0)), np.nan),
                               np.nan, np.array([np.nan]), False, start)
    return PeriodicRunning({name: float(v) for name, v in figures.items()},
                           float(found.trimmed) * float(params.fuel_per_cycle_kg),
                           np.linalg.eigvals(np.asarray(jacobian)), bool(found.converged), found.start)


def figure_derivatives(run: Result, running: PeriodicRunning, names: tuple[str, ...]) -> dict:
    """d figure / d change of each of ``names`` (relative changes) along the periodic running at
    constant fuel per cycle (found without a target): forward-mode AD through the shooting, whose
    derivative optimistix takes by the implicit-function theorem."""
    params, model = fp.made_by(run)
    derivatives = _figure_derivatives(model, tuple(names))(
        jnp.zeros(len(names)), fp.as_arrays(params), running.start, _scale(section_of(run), params))
    return {name: np.asarray(value) for name, value in derivatives.items()}
