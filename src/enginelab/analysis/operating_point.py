"""Operating points (trim) and exact linearisations of a System, for model-based control (the
linearised state-space model of Arifin et al. eq. 109–142, here for any System).

An operating point is a steady state: every continuous state's rate zero, with the targets met
(an output or state at a given value) by the free inputs, the other inputs fixed and the discrete
states held at their initial values. It is found by least squares with Levenberg-Marquardt steps
(optimistix) on Jacobians by automatic differentiation, each unknown scaled by its size; a free
input with bounds (``System.input_bounds``) is mapped smoothly into them, so a trim that needs it
outside them fails with its residuals instead of returning an impossible input.

:func:`linearize` then gives A = ∂f/∂x, B = ∂f/∂u, C = ∂g/∂x, D = ∂g/∂u at that point by forward-mode
differentiation (``jax.jacfwd``) of the system's rates f and outputs g, exact to round-off. Where
f or g has a kink at the point (a ``min`` or ``max`` switching there), ``jacfwd`` gives one side's
slope or a mean that matches neither: each column is therefore also differentiated just to either
side (at the variable ± 1e-7 of its size), and the columns whose sides differ are reported, with
both one-sided columns, in ``LinearModel.kinks`` and a warning.
"""

from __future__ import annotations

import dataclasses
import io
import json
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import scipy.stats

from ..core.system import System, SystemParams
from ..errors import ParameterError, Problem, SimulationError, unknown_choice
from ..io import atomic_write

#: the largest scaled residual a trim may leave: rates per second relative to each state's size,
#: and target errors relative to the target
TRIM_TOLERANCE = 1e-9
#: how far to either side of the point (relative to each variable's size) a column is differentiated
#: again, and how much its sides may differ (relative to their size) before it is a kink
KINK_STEP, KINK_TOLERANCE = 1e-7, 1e-4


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
    #: state or input -> (its column of [A; C] or [B; D] just below the point, just above it), for
    #: those whose two sides differ (a kink); empty where the model is smooth
    kinks: dict[str, tuple[np.ndarray, np.ndarray]] = dataclasses.field(default_factory=dict)

    def poles(self) -> np.ndarray:
        """The eigenvalues of A (1/s)."""
        return np.linalg.eigvals(self.A)

    def modes(self) -> list[dict[str, float]]:
        """Each eigenvalue λ of A with its damping ratio ζ = -Re λ / |λ| (none, NaN, for a pole at
        zero), natural frequency |λ| and time constant τ = -1 / Re λ (infinite for a pole at
        Re λ = 0), slowest first."""
        rows = [{"real_per_s": float(v.real), "imag_rad_s": float(v.imag), "natural_rad_s": float(abs(v)),
                 "damping_ratio": float(-v.real / abs(v)) if abs(v) > 0 else float("nan"),
                 "time_constant_s": float(-1.0 / v.real) if v.real != 0 else float("inf")} for v in self.poles()]
        return sorted(rows, key=lambda row: -abs(row["time_constant_s"]))

    def scaled(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A, B and C with each state and input divided by its size at the operating point (1 where
        it is zero): in SI units the sizes span ten orders (a pressure in Pa, a film in kg)."""
        def size(values):
            return np.array([abs(v) or 1.0 for v in values])
        states = size(self.operating_point.states[n] for n in self.state_names)
        inputs = size(self.operating_point.inputs[n] for n in self.input_names)
        return (self.A * states[None, :] / states[:, None], self.B * inputs[None, :] / states[:, None],
                self.C * states[None, :])

    def gramians(self, horizon_s: float) -> tuple[np.ndarray, np.ndarray]:
        """The controllability and observability Gramians over ``horizon_s`` of the scaled model
        (:meth:`scaled`), W_c(T) = ∫_0^T e^{At} B Bᵀ e^{Aᵀt} dt and W_o(T) = ∫_0^T e^{Aᵀt} Cᵀ C e^{At} dt,
        each from a block matrix exponential over a short step (Van Loan 1978, Computing integrals
        involving the matrix exponential, IEEE TAC 23(3), eq. 1.4) doubled up to the horizon. Over a
        finite horizon they exist for any A, also with
        a pole at zero (an integrator), where python-control's infinite-horizon ``gram`` does not."""
        if not (np.isfinite(horizon_s) and horizon_s > 0):
            raise ParameterError(Problem("horizon_s", horizon_s, "must be a positive time"))
        a, b, c = self.scaled()
        return _finite_gramian(a, b @ b.T, horizon_s), _finite_gramian(a.T, c.T @ c, horizon_s)

    def structure(self, horizon_s: float = 10.0) -> dict[str, float]:
        """Ranks and condition numbers of the controllability matrix [B, AB, …] and observability
        matrix [C; CA; …] (python-control), against the number of states, and the condition
        numbers of the Gramians over ``horizon_s`` (:meth:`gramians`); all of the scaled model."""
        import control

        a, b, c = self.scaled()
        controllability, observability = self.gramians(horizon_s)
        matrices = {"controllability": control.ctrb(a, b), "observability": control.obsv(a, c)}
        result = {"states": len(self.state_names), "horizon_s": float(horizon_s)}
        for name, matrix in matrices.items():
            result[f"{name}_rank"] = int(np.linalg.matrix_rank(matrix))
            result[f"{name}_condition"] = _condition(np.linalg.svd(matrix, compute_uv=False))
        for name, gramian in (("controllability", controllability), ("observability", observability)):
            result[f"{name}_gramian_condition"] = _condition(np.linalg.eigvalsh(gramian)[::-1])
        return result

    def save(self, path: str | Path) -> Path:
        """The model written atomically as ``.npz``, ``.mat`` (MATLAB) or ``.json``: the matrices,
        the names and the operating point."""
        path = Path(path)
        names = {"state_names": list(self.state_names), "input_names": list(self.input_names),
                 "output_names": list(self.output_names)}
        point = {"operating_states": self.operating_point.states, "operating_inputs": self.operating_point.inputs}
        matrices = {name: getattr(self, name) for name in "ABCD"}
        if path.suffix == ".json":
            return atomic_write(path, json.dumps({**{k: v.tolist() for k, v in matrices.items()}, **names, **point},
                                                 indent=1))
        buffer = io.BytesIO()
        if path.suffix == ".npz":
            np.savez(buffer, **matrices, **{k: np.array(v) for k, v in names.items()},
                     operating_point=np.array(json.dumps(point)))
        elif path.suffix == ".mat":
            import scipy.io

            scipy.io.savemat(buffer, {**matrices, **{k: np.array(v, dtype=object) for k, v in names.items()},
                                      "operating_point": json.dumps(point)})
        else:
            raise ParameterError(Problem("path", str(path), "must end in .npz, .mat or .json"))
        return atomic_write(path, buffer.getvalue())

    def to_control(self):
        """The model as a python-control ``StateSpace`` with its signals named (``component/signal``:
        python-control keeps the dot for subsystems)."""
        import control

        def named(names):
            return [name.replace(".", "/") for name in names]
        return control.ss(self.A, self.B, self.C, self.D, states=named(self.state_names),
                          inputs=named(self.input_names), outputs=named(self.output_names))


def _finite_gramian(a: np.ndarray, q: np.ndarray, horizon_s: float) -> np.ndarray:
    """∫_0^T e^{at} q e^{aᵀt} dt. Over a step t short enough that ‖a‖ t ≤ 1, expm([[-a, q],
    [0, aᵀ]] t) = [[·, F12], [0, F22]] gives it as F22ᵀ F12 (Van Loan); the horizon is then
    reached by doubling, W(2t) = W(t) + e^{at} W(t) e^{aᵀt}, which does not lose the fast modes'
    e^{-at} to round-off as one exponential over T would."""
    import scipy.linalg

    n = a.shape[0]
    doublings = max(0, int(np.ceil(np.log2(max(np.linalg.norm(a, 1) * horizon_s, 1.0)))))
    step = horizon_s / 2.0 ** doublings
    exponential = scipy.linalg.expm(np.block([[-a, q], [np.zeros((n, n)), a.T]]) * step)
    gramian, transition = exponential[n:, n:].T @ exponential[:n, n:], exponential[n:, n:].T  # e^{a t}
    for _ in range(doublings):
        gramian = gramian + transition @ gramian @ transition.T
        transition = transition @ transition
    return 0.5 * (gramian + gramian.T)


def _condition(values: np.ndarray) -> float:
    """The largest of (singular or eigen-) ``values`` over the smallest, sorted largest first;
    infinite where the smallest is zero or below round-off of the largest."""
    return float(values[0] / values[-1]) if values[-1] > 1e-15 * values[0] else float("inf")


def _evaluated(system: System, params, states: Mapping, discrete: Mapping, inputs: Mapping):
    """The rates of the system's states (a vector, in their order) and every signal (states and
    outputs by name) at these states and inputs."""
    given = {**states, **discrete}
    rates = system.rhs(0.0, given, inputs, params)
    return jnp.stack([rates[n] for n in system.states]), {**states, **system.output(0.0, given, inputs, params)}


def signals_at(system: System, params, op: OperatingPoint) -> dict:
    """Every state and output of the system at an operating point (numbers, by name)."""
    signals = jax.jit(lambda states, inputs: _evaluated(system, params, states, op.discrete, inputs)[1])
    return {name: float(value) for name, value in signals(op.states, op.inputs).items()}


def _limits(bounds: Mapping[str, float | None]) -> tuple[float, float]:
    """An input's lower and upper bound (-inf, inf where it has none)."""
    low = next((bounds[k] for k in ("ge", "gt") if bounds.get(k) is not None), -np.inf)
    high = next((bounds[k] for k in ("le", "lt") if bounds.get(k) is not None), np.inf)
    return low, high


def _bounded(bounds: Mapping[str, float | None]):
    """(value of w, w of value, the span of w that restarts cover about the guess's) mapping the
    real line into an input's bounds (both: a logistic curve, restarts over 5 % to 95 % of the
    range; one: an exponential from it, restarts up to 20 times nearer or farther; none: the
    identity)."""
    low, high = _limits(bounds)
    if np.isfinite(low) and np.isfinite(high):
        return (lambda w: low + (high - low) * jax.nn.sigmoid(w),
                lambda v: np.log((v - low) / (high - v)), lambda w, r: 3.0 * r)
    if np.isfinite(low):
        return lambda w: low + jnp.exp(w), lambda v: np.log(v - low), lambda w, r: w + 3.0 * r
    if np.isfinite(high):
        return lambda w: high - jnp.exp(w), lambda v: np.log(high - v), lambda w, r: w + 3.0 * r
    return _scaled(1.0)


def _scaled(size: float):
    """(value of w, w of value, restarts' span) for an unbounded input of about this size, the
    restarts within 10 sizes of the guess."""
    return lambda w: w * size, lambda v: v / size, lambda w, r: w + 10.0 * r


#: how many other starts the trim tries when the first ends off a steady state
RESTARTS = 16


def _inside(bounds: Mapping[str, float | None], value: float) -> float:
    """A guess strictly inside an input's bounds (the middle of them if it is not)."""
    low, high = _limits(bounds)
    if low < value < high:
        return value
    if np.isfinite(low) and np.isfinite(high):
        return 0.5 * (low + high)
    return low + 1.0 if np.isfinite(low) else high - 1.0


def _started(start: dict, system: System, params, discrete, inputs) -> dict:
    """The start, each state that is zero there moved by one Newton step on its own rate,
    x - ẋ / (∂ẋ/∂x) (a wall film from nothing to about its steady mass), so that it has a size to be
    scaled by; a state whose rate does not depend on it stays at zero."""
    names = system.states

    def rates(x):
        return _evaluated(system, params, dict(zip(names, x)), discrete, inputs)[0]
    x = np.asarray([float(start[n]) for n in names])
    rate, jacobian = jax.jit(lambda x: (rates(x), jax.jacfwd(rates)(x)))(jnp.asarray(x))
    with np.errstate(divide="ignore", invalid="ignore"):
        step = np.asarray(rate) / np.diagonal(np.asarray(jacobian))
    moved = np.where((x == 0) & np.isfinite(step), x - step, x)
    return {n: float(v) for n, v in zip(names, moved)}


def trim(system: System, params: SystemParams, targets: Mapping[str, float], free_inputs: Iterable[str],
         fixed_inputs: Mapping[str, float], guess: Mapping[str, float] | None = None,
         initial_state: Mapping[str, float] | None = None) -> OperatingPoint:
    """The steady state where each of ``targets`` (a state or output: its value) is met by as many
    ``free_inputs``, the other inputs at ``fixed_inputs`` (see the module docstring). ``guess``
    starts the free inputs (default 0, or the middle of their bounds); ``initial_state`` the states
    (default the system's initial states; a state that is zero there starts from one Newton step on
    its own rate, which gives a wall film about its steady mass). Least squares finds the nearest
    minimum, and a poor guess can end in one that is not a steady state (si-2l at 1500 rpm from a
    load of 0 N·m). The free inputs then start again from :data:`RESTARTS` points spread over
    their spans, and of the steady states found the one nearest the start is returned (there,
    90 N·m). Raises :class:`~enginelab.errors.SimulationError` with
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
    discrete = system.initial_discrete_state(params)
    names = system.states
    first = [_inside(system.input_bounds.get(name, {}), float(guess.get(name, 0.0))) for name in free]
    start = _started({**system.initial_state(params), **(initial_state or {})}, system, params, discrete,
                     {**fixed, **dict(zip(free, first))})
    scale = jnp.asarray([abs(float(start[n])) or 1.0 for n in names])
    # each free input from its unknown: into its bounds, or scaled by its guess's size
    maps = [_bounded(system.input_bounds[name]) if system.input_bounds.get(name) else _scaled(max(abs(value), 1.0))
            for name, value in zip(free, first)]

    def point(z):
        states = {n: z[i] * scale[i] for i, n in enumerate(names)}
        return states, {**fixed, **{n: mapping[0](z[len(names) + j]) for j, (n, mapping) in enumerate(zip(free,
                                                                                                         maps))}}

    def residual(z, _):
        states, inputs = point(z)
        rates, signals = _evaluated(system, params, states, discrete, inputs)
        return jnp.concatenate([rates / scale, jnp.stack([(signals[k] - v) / max(abs(v), 1.0)
                                                          for k, v in targets.items()])])
    z0 = np.asarray([float(start[n]) / float(scale[i]) for i, n in enumerate(names)] +
                    [to_w(value) for (_, to_w, _), value in zip(maps, first)])
    import optimistix as optx

    solver = optx.LevenbergMarquardt(rtol=1e-12, atol=1e-14)

    def solve(z0):
        return optx.least_squares(residual, solver, z0, max_steps=500, throw=False).value

    def worst(left):
        return np.where(np.isfinite(left).all(axis=-1), np.max(np.abs(left), axis=-1), np.inf)
    z, left = jax.jit(lambda z0: (lambda z: (z, residual(z, None)))(solve(z0)))(jnp.asarray(z0))
    left = np.asarray(left)
    if worst(left) > TRIM_TOLERANCE and free:
        # least squares can end in a minimum that is no steady state: then the free inputs start
        # again from points spread over their spans and the states from within half their sizes
        # (a Sobol sequence), all at once. Of the
        # steady states reached, the one whose states are nearest the start is taken (si-2l at
        # 1500 rpm also holds a lean one, its λ loop latched open outside its window)
        spread = 2.0 * scipy.stats.qmc.Sobol(len(names) + len(free), scramble=False).random(RESTARTS) - 1.0
        starts = np.array([np.concatenate([z0[:len(names)] * (1.0 + 0.5 * row[:len(names)]),
                                           [m[2](w, r) for m, w, r in zip(maps, z0[len(names):], row[len(names):])]])
                           for row in spread])
        ends, lefts = jax.jit(jax.vmap(lambda z0: (lambda z: (z, residual(z, None)))(solve(z0))))(jnp.asarray(starts))
        lefts = np.asarray(lefts)
        distance = np.linalg.norm(np.asarray(ends)[:, :len(names)] - z0[:len(names)], axis=1)
        best = int(np.argmin(np.where(worst(lefts) <= TRIM_TOLERANCE, distance, np.inf))) \
            if np.any(worst(lefts) <= TRIM_TOLERANCE) else int(np.argmin(worst(lefts)))
        if worst(lefts[best]) < worst(left):
            z, left = ends[best], lefts[best]
    if worst(left) > TRIM_TOLERANCE:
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
        rates, values = _evaluated(system, params, dict(zip(names, x)), op.discrete,
                                   {**op.inputs, **dict(zip(inputs, u))})
        return rates, jnp.stack([values[n] for n in outputs])
    (a, b), (c, d) = jax.jit(jax.jacfwd(signals, argnums=(0, 1)))(x0, u0)
    kinks = _kinks(lambda z: jnp.concatenate(signals(z[:len(names)], z[len(names):])), jnp.concatenate([x0, u0]),
                   names + inputs)
    if kinks:
        warnings.warn(f"the operating point is on a kink in {', '.join(kinks)}: the slopes to either side differ "
                      "(LinearModel.kinks holds both)", stacklevel=2)
    return LinearModel(*(np.asarray(m) for m in (a, b, c, d)), names, inputs, outputs, op, kinks)


def _kinks(function, z0, names) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The columns of ∂function/∂z, differentiated just below and just above ``z0`` (see the module
    docstring), whose two sides differ."""
    size = jnp.where(jnp.abs(z0) > 0, jnp.abs(z0), 1.0)

    def column(direction, side):
        return jax.jvp(function, (z0 + side * KINK_STEP * size * direction,), (direction,))[1]
    directions = jnp.eye(len(z0))
    below, above = (np.asarray(jax.jit(jax.vmap(column, (0, None)))(directions, side)) for side in (-1.0, 1.0))
    # an entry differs beyond the tolerance of its own size and of its row's largest (so that two
    # round-off values about zero do not count)
    size = np.maximum(np.abs(above), np.abs(below))
    differ = np.abs(above - below) > KINK_TOLERANCE * np.maximum(size, size.max(axis=0, initial=0.0) + 1e-300)
    return {names[j]: (below[j], above[j]) for j in range(len(z0)) if differ[j].any()}
