"""Periodic steady state of any model with a cycle: the fixed point of its cycle-to-cycle map.

A model with a cycle (a crank-angle cylinder over 720°, a free piston from one inner dead point
to the next) has a cycle-to-cycle map Φ: the states that carry over (the ``unknowns``) at the
start of a cycle go to those at the start of the next, by one run of its
:class:`~enginelab.core.simulation.Simulation` (``solve``, a run of one cycle: a fixed duration, or
``stop_at`` the cycle's event). The periodic steady state is the fixed point Φ(z) = z, on the
unknowns each scaled by its size, found by shooting with optimistix's chord method (Newton's with
the Jacobian from forward-mode AD through the cycle, taken once at the guess), or by fixed-point
iteration (the cycle repeated until it repeats itself: cheaper where the map contracts strongly).
A :class:`Trim` adds a value (a parameter or an input) and a condition on the cycle: to the
shooting's unknowns (a fuel that holds a delivery pressure), or to the repeated cycles, moved after
each by its update as a controller would (an ignition angle that holds CA50). The map's Jacobian
at the fixed point gives the Floquet multipliers (how fast a disturbance dies from cycle to cycle)
and, by the implicit-function theorem, the derivatives of the periodic state by the parameters
(Aprille & Trick, Proc. IEEE 60, 1972: shooting for periodic steady states).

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


@functools.partial(jax.tree_util.register_dataclass, data_fields=["guess"],
                   meta_fields=["apply", "residual", "update"])
@dataclasses.dataclass(frozen=True)
class Trim:
    """A value trimmed so that the periodic cycle meets one more condition (a fuel that holds a
    delivery pressure, an ignition angle that holds CA50): ``apply(params, inputs, value)`` gives
    the parameters and inputs at ``value`` (``guess`` to start from), ``residual(params, result)``
    the condition on the cycle's Result, zero where it is met (the chord method solves for it).
    ``update(value, result)``, where given, is the value for the next cycle after one at ``value``,
    as a controller moves it: the fixed-point method repeats it beside the cycle until both repeat.
    A pytree: its guess may be traced, its functions are static."""

    apply: Callable
    residual: Callable
    guess: float = 1.0
    update: Callable | None = None


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class PeriodicSteadyState:
    """The start of the periodic cycle (every state the run starts from, the ``unknowns`` at their
    fixed point), the trim's value (1 without one), whether the shooting converged, and the steps
    it took."""

    start: dict
    trimmed: jax.Array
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
    its size at the guess), to ``tolerance`` of each scaled unknown; with ``trim``, at the value
    that meets its condition too. ``method``: "chord" (shooting), or "fixed-point" (the cycles
    repeated until they repeat themselves to the tolerance, a trim's value moved by its ``update``
    after each: cheaper where the map contracts strongly, its largest multiplier far below 1, since
    a chord step's Jacobian costs a cycle a state). Traceable; a solve that did not converge says
    so in ``converged``."""
    if method not in METHODS:
        raise ParameterError(unknown_choice("method", method, list(METHODS)))
    if trim is not None and method != "chord" and trim.update is None:
        raise ParameterError(Problem("method", method, "a trim without an update needs the chord method (\"chord\")"))
    guess = jnp.stack([jnp.asarray(start[name], dtype=float) for name in unknowns])
    sizes = jnp.abs(guess) if scale is None else jnp.stack([jnp.asarray(scale[name], dtype=float) for name in unknowns])
    value = jnp.asarray(1.0 if trim is None else trim.guess, dtype=float)

    def cycle(z, value):
        trimmed = (params, inputs) if trim is None else trim.apply(params, inputs, value)
        end, result = cycle_map(simulation, unknowns, trimmed[0], start, trimmed[1])(z * sizes)
        return end / sizes, trimmed[0], result
    if method == "fixed-point":
        def repeated(y, _):
            end, _, result = cycle(*y)
            return end, y[1] if trim is None else jnp.asarray(trim.update(y[1], result), dtype=float)
        found = optx.fixed_point(repeated, optx.FixedPointIteration(rtol=tolerance, atol=tolerance),
                                 (guess / sizes, value), max_steps=MAX_STEPS, throw=False)
        fixed, value = found.value
    else:
        def residual(z, _):
            end, trimmed, result = cycle(z[:len(unknowns)], value if trim is None else z[-1])
            change = end - z[:len(unknowns)]
            return change if trim is None else jnp.append(change, trim.residual(trimmed, result))
        z = guess / sizes if trim is None else jnp.append(guess / sizes, value)
        found = optx.root_find(residual, optx.Chord(rtol=tolerance, atol=tolerance), z, max_steps=MAX_STEPS,
                               throw=False)
        fixed, value = found.value[:len(unknowns)], value if trim is None else found.value[-1]
    return PeriodicSteadyState({**start, **dict(zip(unknowns, fixed * sizes))}, value,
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
