"""Periodic steady state of any model with a cycle: the fixed point of its cycle-to-cycle map.

A model with a cycle (a crank-angle cylinder over 720°, a free piston from one inner dead point
to the next) has a cycle-to-cycle map Φ: the states that carry over (the ``unknowns``) at the
start of a cycle go to those at the start of the next, by one run of its
:class:`~enginelab.core.simulation.Simulation` (``solve``, a run of one cycle: a fixed duration, or
``stop_at`` the cycle's event). The periodic steady state is the fixed point Φ(z) = z, on the
unknowns each scaled by its size, found by shooting with optimistix's chord method (Newton's with
the Jacobian from forward-mode AD through the cycle, taken once at the guess), or by fixed-point
iteration (the cycle repeated until it repeats itself: cheaper where the map contracts strongly).
A :class:`Trim` adds a parameter and a condition on the cycle to the shooting (a fuel that holds a
delivery pressure). The map's Jacobian at the fixed point gives the Floquet multipliers (how fast
a disturbance dies from cycle to cycle) and, by the implicit-function theorem, the derivatives of
the periodic state by the parameters (Aprille & Trick, Proc. IEEE 60, 1972: shooting for periodic
steady states).

:func:`periodic_steady_state` is traceable (``jit``, ``vmap``, ``jacfwd`` through it by optimistix's
implicit derivative); :func:`floquet_multipliers` is its concrete companion.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Mapping, Sequence

import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from ..errors import ParameterError, Problem, unknown_choice
from .simulation import Simulation
from .system import SystemParams

#: the default tolerance on the scaled unknowns (relative and absolute)
TOLERANCE = 1e-10
#: the most steps a solve takes
MAX_STEPS = 32
#: the ways a periodic steady state is found (see :func:`periodic_steady_state`)
METHODS = ("chord", "fixed-point")


@dataclasses.dataclass(frozen=True)
class Trim:
    """A parameter trimmed so that the periodic cycle meets one more condition (a delivery pressure
    held by the fuel): ``apply(params, factor)`` gives the parameters at ``factor`` (1: as given),
    ``residual(params, result)`` the condition on the cycle's Result, zero where it is met."""

    apply: Callable
    residual: Callable


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class PeriodicSteadyState:
    """The start of the periodic cycle (every state the run starts from, the ``unknowns`` at their
    fixed point), the trim's factor (1 without one), whether the shooting converged, and the chord
    steps it took."""

    start: dict
    factor: jax.Array
    converged: jax.Array
    steps: jax.Array


def cycle_map(simulation: Simulation, unknowns: Sequence[str], params: SystemParams, start: Mapping[str, object],
              inputs: Mapping[str, object] | None = None):
    """Φ: the unknowns at a cycle's start (a vector in the order of ``unknowns``) -> those at its
    end, by one run of ``simulation`` from ``start`` with them (traceable); with the run's Result."""
    def mapped(vector):
        result = simulation.solve(params, inputs, {**start, **dict(zip(unknowns, vector))})
        return jnp.stack([result[name][-1] for name in unknowns]), result
    return mapped


def periodic_steady_state(simulation: Simulation, unknowns: Sequence[str], params: SystemParams,
                          start: Mapping[str, object], inputs: Mapping[str, object] | None = None,
                          scale: Mapping[str, object] | None = None, trim: Trim | None = None,
                          method: str = "chord", tolerance: float = TOLERANCE) -> PeriodicSteadyState:
    """The periodic steady state of the cycle ``simulation`` runs, from ``start`` (its states at a
    cycle's start; ``unknowns`` there are the guess), each unknown scaled by its ``scale`` (default:
    its size at the guess), to ``tolerance`` of each scaled unknown; with ``trim``, at the factor
    of its parameter that meets its condition too. ``method``: "chord" (shooting), or
    "fixed-point" (the cycles repeated until they repeat themselves to the tolerance: cheaper where
    the map contracts strongly, its largest multiplier far below 1, since a chord step's Jacobian
    costs a cycle a state; no trim). Traceable; a solve that did not converge says so in
    ``converged``."""
    if method not in METHODS:
        raise ParameterError(unknown_choice("method", method, list(METHODS)))
    if trim is not None and method != "chord":
        raise ParameterError(Problem("method", method, "a trim needs the chord method (\"chord\")"))
    guess = jnp.stack([jnp.asarray(start[name], dtype=float) for name in unknowns])
    sizes = jnp.abs(guess) if scale is None else jnp.stack([jnp.asarray(scale[name], dtype=float) for name in unknowns])
    if method == "fixed-point":
        def repeated(z, _):
            return cycle_map(simulation, unknowns, params, start, inputs)(z * sizes)[0] / sizes
        found = optx.fixed_point(repeated, optx.FixedPointIteration(rtol=tolerance, atol=tolerance), guess / sizes,
                                 max_steps=MAX_STEPS, throw=False)
        return PeriodicSteadyState({**start, **dict(zip(unknowns, found.value * sizes))}, jnp.asarray(1.0),
                                   found.result == optx.RESULTS.successful, found.stats["num_steps"])

    def residual(z, _):
        trimmed = params if trim is None else trim.apply(params, z[-1])
        end, result = cycle_map(simulation, unknowns, trimmed, start, inputs)(z[:len(unknowns)] * sizes)
        change = end / sizes - z[:len(unknowns)]
        return change if trim is None else jnp.append(change, trim.residual(trimmed, result))
    z = guess / sizes if trim is None else jnp.append(guess / sizes, 1.0)
    found = optx.root_find(residual, optx.Chord(rtol=tolerance, atol=tolerance), z, max_steps=MAX_STEPS, throw=False)
    fixed = found.value[:len(unknowns)] * sizes
    return PeriodicSteadyState({**start, **dict(zip(unknowns, fixed))},
                               jnp.asarray(1.0) if trim is None else found.value[-1],
                               found.result == optx.RESULTS.successful, found.stats["num_steps"])


def floquet_multipliers(simulation: Simulation, unknowns: Sequence[str], params: SystemParams,
                        periodic: PeriodicSteadyState, inputs: Mapping[str, object] | None = None) -> np.ndarray:
    """The eigenvalues of the cycle map's Jacobian dΦ/dz at the periodic state (forward-mode AD
    through one cycle): all inside the unit circle where the periodic running is stable, the
    largest saying how much of a disturbance a cycle leaves."""
    vector = jnp.stack([jnp.asarray(periodic.start[name], dtype=float) for name in unknowns])
    jacobian = _map_jacobian(simulation, tuple(unknowns))(params, periodic.start, inputs, vector)
    return np.linalg.eigvals(np.asarray(jacobian))


@functools.cache
def _map_jacobian(simulation: Simulation, unknowns: tuple[str, ...]):
    """dΦ/dz as a function of (params, start, inputs, z), compiled once per simulation."""
    return jax.jit(lambda params, start, inputs, vector: jax.jacfwd(
        lambda v: cycle_map(simulation, unknowns, params, start, inputs)(v)[0])(vector))
