"""Operating points (trim) and exact linearisations of a System, for model-based control.

An operating point is a steady state: every continuous state's rate zero, with the targets met
(an output or state at a given value) by the free inputs, the other inputs fixed and the discrete
states held at their initial values. It is found by least squares with Levenberg-Marquardt steps
(optimistix) on Jacobians by automatic differentiation, each unknown scaled by its size; a free
input with bounds (``System.input_bounds``) is mapped smoothly into them, so a trim that needs it
outside them fails with its residuals instead of returning an impossible input.

:func:`linearize` then gives A = ∂f/∂x, B = ∂f/∂u, C = ∂g/∂x, D = ∂g/∂u at that point by forward-mode
differentiation (``jax.jacfwd``) of the system's rates f and outputs g, exact to round-off.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping

import jax
import jax.numpy as jnp
import numpy as np

from .errors import ParameterError, Problem, SimulationError, unknown_choice
from .system import System, SystemParams

#: the largest scaled residual a trim may leave: rates per second relative to each state's size,
#: and target errors relative to the target
TRIM_TOLERANCE = 1e-9


@dataclasses.dataclass(frozen=True)
class OperatingPoint:
    """A steady state of a system: its continuous states, held discrete states and every input."""

    states: dict[str, float]
    discrete: dict[str, float]
    inputs: dict[str, float]


@dataclasses.dataclass(frozen=True)
class LinearModel:
    """ẋ = A x + B u, y = C x + D u in deviations from ``operating_point``, named and in SI units."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    operating_point: OperatingPoint

    def poles(self) -> np.ndarray:
        """The eigenvalues of A (1/s)."""
        return np.linalg.eigvals(self.A)

    def to_control(self):
        """The model as a python-control ``StateSpace`` with its signals named (``component/signal``:
        python-control keeps the dot for subsystems)."""
        import control

        def named(names):
            return [name.replace(".", "/") for name in names]
        return control.ss(self.A, self.B, self.C, self.D, states=named(self.state_names),
                          inputs=named(self.input_names), outputs=named(self.output_names))


def _bounded(bounds: Mapping[str, float | None]):
    """(value of w, w of value) mapping the real line into an input's bounds (both: a logistic
    curve; one: an exponential from it; none: the identity)."""
    low = next((bounds[k] for k in ("ge", "gt") if bounds.get(k) is not None), None)
    high = next((bounds[k] for k in ("le", "lt") if bounds.get(k) is not None), None)
    if low is not None and high is not None:
        return (lambda w: low + (high - low) * jax.nn.sigmoid(w),
                lambda v: np.log((v - low) / (high - v)))
    if low is not None:
        return lambda w: low + jnp.exp(w), lambda v: np.log(v - low)
    if high is not None:
        return lambda w: high - jnp.exp(w), lambda v: np.log(high - v)
    return lambda w: w, lambda v: v


def _scaled(size: float):
    """(value of w, w of value) for an unbounded input of about this size."""
    return lambda w: w * size, lambda v: v / size


def _inside(bounds: Mapping[str, float | None], value: float) -> float:
    """A guess strictly inside an input's bounds (the middle of them if it is not)."""
    low = next((bounds[k] for k in ("ge", "gt") if bounds.get(k) is not None), -np.inf)
    high = next((bounds[k] for k in ("le", "lt") if bounds.get(k) is not None), np.inf)
    if low < value < high:
        return value
    if np.isfinite(low) and np.isfinite(high):
        return 0.5 * (low + high)
    return low + 1.0 if np.isfinite(low) else high - 1.0


def find_operating_point(system: System, params: SystemParams, targets: Mapping[str, float],
                         free_inputs: Iterable[str], fixed_inputs: Mapping[str, float],
                         guess: Mapping[str, float] | None = None,
                         initial_state: Mapping[str, float] | None = None) -> OperatingPoint:
    """The steady state where each of ``targets`` (a state or output: its value) is met by as many
    ``free_inputs``, the other inputs at ``fixed_inputs`` (see the module docstring). ``guess``
    starts the free inputs (default 0, or the middle of their bounds); ``initial_state`` the states
    (default the system's initial states). Raises :class:`~enginelab.errors.SimulationError` with
    the largest residuals when no such steady state exists."""
    targets, free, fixed, guess = dict(targets), list(free_inputs), dict(fixed_inputs), dict(guess or {})
    known = list(dict.fromkeys(system.states + system.outputs))
    problems = [unknown_choice("targets", name, known) for name in targets if name not in known]
    problems += [Problem(f"targets.{name}", value, "must be a finite number") for name, value in targets.items()
                 if not np.isfinite(value)]
    problems += [unknown_choice("free_inputs", name, list(system.inputs)) for name in free if name not in system.inputs]
    problems += [unknown_choice("fixed_inputs", name, list(system.inputs)) for name in fixed
                 if name not in system.inputs]
    problems += [Problem(f"fixed_inputs.{name}", fixed[name], "is also a free input") for name in free if name in fixed]
    problems += [Problem(f"fixed_inputs.{name}", "missing", "an input that is not free needs a value")
                 for name in system.inputs if name not in free and name not in fixed]
    if len(targets) != len(free):
        problems.append(Problem("targets", list(targets), f"must be as many as the free inputs ({len(free)}: "
                                f"{', '.join(free) or 'none'})"))
    if problems:
        raise ParameterError(problems)
    start = {**system.initial_state(params), **(initial_state or {})}
    discrete = system.initial_discrete_state(params)
    names = system.states
    scale = jnp.asarray([abs(float(start[n])) or 1.0 for n in names])
    first = [_inside(system.input_bounds.get(name, {}), float(guess.get(name, 0.0))) for name in free]
    # each free input from its unknown: into its bounds, or scaled by its guess's size
    maps = [_bounded(system.input_bounds[name]) if system.input_bounds.get(name) else _scaled(max(abs(value), 1.0))
            for name, value in zip(free, first)]

    def point(z):
        states = {n: z[i] * scale[i] for i, n in enumerate(names)}
        return states, {**fixed, **{n: to_value(z[len(names) + j]) for j, (n, (to_value, _)) in enumerate(zip(free,
                                                                                                           maps))}}

    def residual(z, _):
        states, inputs = point(z)
        rates = system.rhs(0.0, {**states, **discrete}, inputs, params)
        signals = {**states, **system.output(0.0, {**states, **discrete}, inputs, params)}
        return jnp.stack([rates[n] / scale[i] for i, n in enumerate(names)] +
                         [(signals[k] - v) / max(abs(v), 1.0) for k, v in targets.items()])
    z0 = jnp.asarray([float(start[n]) / float(scale[i]) for i, n in enumerate(names)] +
                     [to_w(value) for (_, to_w), value in zip(maps, first)])
    import optimistix as optx

    solver = optx.LevenbergMarquardt(rtol=1e-12, atol=1e-14)
    z = jax.jit(lambda z0: optx.least_squares(residual, solver, z0, max_steps=500, throw=False).value)(z0)
    left = np.asarray(residual(z, None))
    if not np.all(np.isfinite(left)) or np.max(np.abs(left)) > TRIM_TOLERANCE:
        labels = [f"d({n})/dt" for n in names] + [f"{k} - {v:g}" for k, v in targets.items()]
        worst = np.argsort(-np.nan_to_num(np.abs(left), nan=np.inf))[:3]
        raise SimulationError("the operating point", f"the targets {targets}", "was not found: no steady state "
                              "meets them (largest scaled residuals: " + ", ".join(f"{labels[i]} {left[i]:.3g}"
                                                                                    for i in worst) + ")")
    states, inputs = point(z)
    return OperatingPoint({n: float(v) for n, v in states.items()}, {n: float(v) for n, v in discrete.items()},
                          {n: float(v) for n, v in inputs.items()})


def linearize(system: System, params: SystemParams, op: OperatingPoint, inputs: Iterable[str],
              outputs: Iterable[str]) -> LinearModel:
    """The exact linearisation at ``op`` (see the module docstring) from the ``inputs`` named to
    the ``outputs`` named (states or outputs), every continuous state a state of the model."""
    inputs, outputs = tuple(inputs), tuple(outputs)
    known = list(dict.fromkeys(system.states + system.outputs))
    problems = [unknown_choice("inputs", name, list(system.inputs)) for name in inputs if name not in system.inputs]
    problems += [unknown_choice("outputs", name, known) for name in outputs if name not in known]
    if problems:
        raise ParameterError(problems)
    names = system.states
    x0 = jnp.asarray([op.states[n] for n in names])
    u0 = jnp.asarray([op.inputs[n] for n in inputs])

    def signals(x, u):
        states = {**dict(zip(names, x)), **op.discrete}
        given = {**op.inputs, **dict(zip(inputs, u))}
        rates = system.rhs(0.0, states, given, params)
        values = {**dict(zip(names, x)), **system.output(0.0, states, given, params)}
        return jnp.stack([rates[n] for n in names]), jnp.stack([values[n] for n in outputs])
    (a, b), (c, d) = jax.jit(jax.jacfwd(signals, argnums=(0, 1)))(x0, u0)
    return LinearModel(*(np.asarray(m) for m in (a, b, c, d)), names, inputs, outputs, op)
