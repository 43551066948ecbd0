"""The free-piston gasifier's periodic running found directly: Newton shooting on the cycle-to-cycle
map, its Floquet multipliers, and its derivatives with respect to the parameters by the
implicit-function theorem.

The map takes the state at one inner dead point (IDP), just after the burn there begins, to the
state at the next. Its residual and its Jacobian (forward-mode AD through the event-located cycle)
are compiled once; SciPy's MINPACK hybrid Newton method solves it at the edge. (optimistix's Newton,
traced around the same cycle, compiles for minutes where the Jacobian alone compiles in seconds.)
Model II's x_d5 follows the previous IDP exactly here: the dead band of the settling runs (ME-240
§3.1.2, there against hunting) would make every IDP within it a periodic running, so the shooting
sets it to zero.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from scipy import optimize

from ..components import free_piston as fp

#: the states that carry over from one cycle to the next: position, the receiver, the charge trapped
#: on the way in (blown down on the way out), and the anchors of the burn and the compressor at IDP
UNKNOWNS = ("position_m", "receiver_mass_kg", "receiver_energy_j", "anchor_pressure_pa", "anchor_volume_m3",
            "event_volume_m3", "compressor_anchor_pressure_pa", "compressor_anchor_volume_m3", "idp_reference_m",
            "next_heat_volume_m3", "heat_j", "cylinder_energy_j", "trapped_kg")
#: Newton's tolerance on the scaled unknowns (each over its size at the guess)
SHOOTING_TOLERANCE = 1e-11


class Section(NamedTuple):
    """Every state of the gasifier at an IDP, of which :data:`UNKNOWNS` are the unknowns of the
    periodic running and the rest are kept."""

    states: dict

    def vector(self):
        return jnp.stack([self.states[name] for name in UNKNOWNS])

    def with_vector(self, vector):
        states = {**self.states, **dict(zip(UNKNOWNS, vector)), "speed_m_s": jnp.asarray(0.0),
                  "cycle_start_s": jnp.asarray(0.0), "last_dead_point_s": jnp.asarray(0.0)}
        # just after IDP the burn's anchor is the cycle's peak pressure
        return Section({**states, "cycle_peak_pressure_pa": states["anchor_pressure_pa"]})


def section_of(run: fp.FreePistonRun) -> Section:
    """The state at the end of a run (an IDP, the next cycle begun)."""
    return Section({name: jnp.asarray(value) for name, value in run.end.items()})


def cycle_map(model: fp.FreePistonModel, p: fp.FreePistonParams, section: Section, vector):
    """One cycle from the section's state with ``vector`` as its unknowns, run by the core to the
    next IDP: the next state's unknowns and the cycle's record."""
    start = section.with_vector(vector)
    result = fp.simulation(model, 1, forward_mode=True).solve(
        {"piston": p}, initial_state={f"piston.{name}": value for name, value in start.states.items()})
    end = {name: result[f"piston.{name}"][-1] for name in start.states}
    return Section(end).vector(), {name: end[f"last_{name}"] for name in fp.RECORD}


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


def _residual(model, z, p, section, scale, target_pa):
    """The shooting's residual: the scaled change of the state over a cycle and, last, the fuel's
    equation (its factor z[-1] = 1, or with ``target_pa`` > 0 the receiver's pressure on it); with
    the cycle's figures as the auxiliary output."""
    p = p.replace(timing_dead_band_m=0.0, fuel_per_cycle_kg=z[-1] * p.fuel_per_cycle_kg)
    vector = z[:-1] * scale
    following, record = cycle_map(model, p, section, vector)
    figures = fp.cycle_figures(p, record)
    fuel = jnp.where(target_pa > 0.0, figures["receiver_pressure_pa"] / target_pa - 1.0, z[-1] - 1.0)
    return jnp.append((following - vector) / scale, fuel), figures


@functools.cache
def _newton_step(model: fp.FreePistonModel):
    """The residual, its Jacobian in the unknowns and the figures, compiled once for any parameters."""
    def residual(z, *rest):
        value, figures = _residual(model, z, *rest)
        return value, (value, figures)

    def with_jacobian(z, *rest):
        jacobian, (value, figures) = jax.jacfwd(residual, has_aux=True)(z, *rest)
        return value, jacobian, figures
    return jax.jit(with_jacobian)


@functools.cache
def _implicit_pieces(model: fp.FreePistonModel, names: tuple[str, ...]):
    """The residual's and the figures' Jacobians in the unknowns and in the relative changes of the
    parameters ``names`` (for the implicit-function theorem), compiled."""
    def derivatives(z, changes, p, *rest):
        residual, figures = jax.jacfwd(lambda z, c: _residual(model, z, with_changes(p, names, c), *rest),
                                       argnums=(0, 1))(z, changes)
        return (*residual, {name: pair[0] for name, pair in figures.items()},
                {name: pair[1] for name, pair in figures.items()})
    return jax.jit(derivatives)


def _scale(section: Section, p: fp.FreePistonParams):
    """The unknowns' sizes: their values at the guess, the heat left at IDP (often none) on the
    scale of the fuel's heat."""
    heat = UNKNOWNS.index("heat_j")
    return jnp.abs(section.vector()).at[heat].set(fp.fuel_heat_j(p))


@dataclasses.dataclass(frozen=True)
class PeriodicRunning:
    """The periodic running: its figures (:func:`~enginelab.components.free_piston.cycle_figures`), the fuel per
    cycle it needed, the Floquet multipliers of the cycle-to-cycle map at that fuel, whether Newton
    converged, and what the derivatives need (the unknowns, their scale, the section)."""

    figures: dict
    fuel_per_cycle_kg: float
    multipliers: np.ndarray
    converged: bool
    solution: np.ndarray
    scale: np.ndarray
    section: Section

    @property
    def settling_cycles(self) -> float:
        """Cycles for a disturbance to shrink a thousandfold, from the largest multiplier."""
        largest = float(np.max(np.abs(self.multipliers)))
        return float(np.log(1e-3) / np.log(largest)) if largest < 1.0 else float("inf")


def periodic_running(run: fp.FreePistonRun, target: DeliveryTarget | None = None,
                     params: fp.FreePistonParams | None = None, near: PeriodicRunning | None = None) -> PeriodicRunning:
    """The periodic running near the end of ``run`` (its guess, or ``near``'s solution, found from
    the same run), by Newton shooting; with ``target``, at the fuel per cycle that meets it; with
    ``params``, of those parameters instead of the run's."""
    params = run.params if params is None else params
    section = section_of(run)
    scale = _scale(section, run.params)
    target_pa = 0.0 if target is None else target.pressure_pa(params)
    with_jacobian = _newton_step(run.model)
    rest = (fp.as_arrays(params), section, scale, target_pa)

    def shot(z):
        """The residual, its Jacobian and the figures at ``z``; NaN where the cycle from ``z``
        diverges (a guess the pistons cannot run), which the core's traced run reports by raising."""
        try:
            return with_jacobian(jnp.asarray(z), *rest)
        except ValueError as error:
            if "diverged" not in str(error):
                raise
            return (np.full(len(z), np.nan), np.full((len(z), len(z)), np.nan),
                    dict.fromkeys(fp.cycle_figures(params, dict.fromkeys(fp.RECORD, 1.0)), np.nan))

    def equations(z):
        value, jacobian, _ = shot(z)
        return np.asarray(value), np.asarray(jacobian)

    guess = np.ones(len(scale) + 1) if near is None else near.solution
    found = optimize.root(equations, guess, jac=True, method="hybr",
                          options={"xtol": SHOOTING_TOLERANCE})
    value, jacobian, figures = shot(found.x)
    converged = bool(found.success and np.max(np.abs(np.asarray(value))) < 1e-8)
    states = np.asarray(jacobian)[:-1, :-1] + np.eye(len(scale))  # d(next)/d(this), scaled alike
    fuel_kg = float(found.x[-1] * params.fuel_per_cycle_kg)
    return PeriodicRunning({name: float(v) for name, v in figures.items()}, fuel_kg, np.linalg.eigvals(states),
                           converged, found.x, np.asarray(scale), section)


def figure_derivatives(run: fp.FreePistonRun, running: PeriodicRunning, names: tuple[str, ...]) -> dict:
    """d figure / d change of each of ``names`` (relative changes) along the periodic running at
    constant fuel per cycle (found without a target), by the implicit-function theorem:
    dz/dc = -(∂r/∂z)⁻¹ ∂r/∂c, dF/dc = ∂F/∂c + ∂F/∂z dz/dc."""
    residual_z, residual_c, figures_z, figures_c = _implicit_pieces(run.model, names)(
        jnp.asarray(running.solution), jnp.zeros(len(names)), fp.as_arrays(run.params), running.section,
        jnp.asarray(running.scale), 0.0)
    dz = -np.linalg.solve(np.asarray(residual_z), np.asarray(residual_c))
    return {name: np.asarray(figures_c[name]) + np.asarray(figures_z[name]) @ dz for name in figures_c}
