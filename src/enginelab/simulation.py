"""Simulation: compile a System once, run it for many parameter sets and inputs.

The whole run is one ``jax.jit``-compiled ``lax.scan`` of fixed steps of an explicit Runge-Kutta
method: classical fourth order by default, Heun's second order or Euler's first (Simulink's ode4,
ode2, ode1) for models whose time constants are long against the step. External inputs are given
at the step times and interpolated linearly within a step (a step input therefore ramps over one
step). After every step the components' ``update`` runs (discrete states: sampling, events, mode
switches). Parameters, initial states and inputs are arguments of the compiled function, so new
values re-use the compilation.

A run whose states stop being finite raises :class:`~enginelab.errors.SimulationError` naming the
first such state and the time.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import jax
import jax.numpy as jnp
import numpy as np

from .errors import ParameterError, Problem, SimulationError, unknown_choice
from .results import Result
from .system import System, SystemParams


def _vector(scalars: list) -> jax.Array:
    return jnp.asarray(scalars, dtype=float).reshape(len(scalars))


#: Fixed-step explicit Runge-Kutta methods as Butcher tableaux (nodes c, matrix a, weights b):
#: Simulink's ode1, ode2 and ode4.
METHODS = {
    "euler": ((0.0,), ((),), (1.0,)),
    "heun": ((0.0, 1.0), ((), (1.0,)), (0.5, 0.5)),
    "rk4": ((0.0, 0.5, 0.5, 1.0), ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)), (1 / 6, 1 / 3, 1 / 3, 1 / 6)),
}


def _runge_kutta_step(method: str, derivative, time_s, x, inputs, next_inputs, step_s):
    """One step of an explicit Runge-Kutta method of :data:`METHODS` for ``x' = derivative(t, x, u)``
    on a state vector; the inputs go linearly from ``inputs`` to ``next_inputs`` over the step."""
    nodes, matrix, weights = METHODS[method]
    rates = []
    for c, row in zip(nodes, matrix):
        u = jax.tree.map(lambda a, b, c=c: a + c * (b - a), inputs, next_inputs) if c else inputs
        stage = x + step_s * sum(a * k for a, k in zip(row, rates) if a) if any(row) else x
        rates.append(derivative(time_s + c * step_s, stage, u))
    return x + step_s * sum(b * k for b, k in zip(weights, rates))


class Simulation:
    """A System integrated with fixed steps of ``step_s`` (``method`` of :data:`METHODS`) for ``duration_s``.

    ``run(params, inputs)`` takes inputs as scalars (constant) or arrays of one value per step
    (``simulation.time_s`` gives the step times), and returns a :class:`Result` with every state
    and output at every step time and at the end; ``record`` narrows the outputs to those named
    (the others are then not evaluated at all).

    By default the parameters are arguments of the compiled run, so any parameter set reuses one
    compilation (sweeps, calibration, gradients). ``fixed_params`` instead compiles one parameter
    set in as constants: XLA then folds everything that depends on parameters alone, and a step
    runs many times faster (see BENCHMARKS.md), at the price of a compilation per parameter set.
    """

    def __init__(self, system: System, step_s: float, duration_s: float, fixed_params: SystemParams | None = None,
                 method: str = "rk4", record: Iterable[str] | None = None):
        if not step_s > 0 or not duration_s >= step_s:
            raise ParameterError([Problem("step_s", step_s, "must be > 0"),
                                  Problem("duration_s", duration_s, f"must be ≥ step_s = {step_s}")])
        if method not in METHODS:
            raise ParameterError(unknown_choice("method", method, list(METHODS)))
        self.system, self.step_s, self.method = system, float(step_s), method
        self.steps = int(round(duration_s / step_s))
        self.time_s = np.arange(self.steps) * self.step_s
        self.fixed_params = fixed_params
        #: names of the recorded signals: every state, and the outputs in ``record`` (default: all)
        outputs = system.outputs if record is None else tuple(record)
        unknown = [name for name in outputs if name not in system.outputs]
        if unknown:
            raise ParameterError([unknown_choice("record", name, list(system.outputs)) for name in unknown])
        self.signal_names = tuple(dict.fromkeys(system.states + system.discrete_states + outputs))
        if fixed_params is None:
            self._run = jax.jit(self._integrate)
        else:  # the parameters are not even passed: nothing to flatten per call
            compiled = jax.jit(lambda *args: self._integrate(fixed_params, *args))
            self._run = lambda _, *args: compiled(*args)
            self._fixed_initial = self._initial_values(fixed_params)

    def _unpack(self, vector) -> dict:
        """States and discrete states by name from the packed vector the scan carries."""
        return dict(zip(self.system.states + self.system.discrete_states, vector))

    def _pack(self, states, discrete) -> jax.Array:
        system = self.system
        return _vector([states[k] for k in system.states] + [discrete[k] for k in system.discrete_states])

    def _integrate(self, params, initial, inputs):
        """The compiled run. The scan carries one vector of all states and records only that;
        the outputs at every step are then evaluated in one vectorised pass over the history.
        (XLA fuses a step on one vector into a few kernels; a step that builds many separate
        signals costs one kernel each, and on a CPU that launch overhead is the run time.)"""
        system, dt, count = self.system, self.step_s, len(self.system.states)

        def derivative(t, x, u, discrete):
            rates = system.rhs(t, {**dict(zip(system.states, x)), **discrete}, u, params)
            return _vector([rates[k] for k in system.states])

        def step(vector, xs):
            t, u, u_next = xs
            discrete = dict(zip(system.discrete_states, vector[count:]))
            x = _runge_kutta_step(self.method, lambda *a: derivative(*a, discrete), t, vector[:count], u, u_next, dt)
            x, discrete = system.update(t + dt, dict(zip(system.states, x)), discrete, u_next, params)
            return self._pack(x, discrete), vector

        def outputs(t, vector, u):
            all_states = self._unpack(vector)
            return {**all_states, **system.output(t, all_states, u, params)}
        times = jnp.asarray(self.time_s)
        next_inputs = jax.tree.map(lambda v: jnp.append(v[1:], v[-1:]), inputs)  # the last value is held
        last, history = jax.lax.scan(step, initial, (times, inputs, next_inputs))
        end = times[-1] + dt, last, jax.tree.map(lambda v: v[-1], inputs)
        signals, final = jax.vmap(outputs)(times, history, inputs), outputs(*end)
        return jnp.stack([jnp.append(signals[k], final[k]) for k in self.signal_names])  # one transfer

    def _input_arrays(self, inputs: Mapping[str, object]) -> dict[str, jax.Array]:
        problems = [Problem(name, "missing", "external input of the system; give a value or an array")
                    for name in self.system.inputs if name not in inputs]
        problems += [Problem(name, value, f"not an external input; inputs are: {', '.join(self.system.inputs)}")
                     for name, value in inputs.items() if name not in self.system.inputs]
        arrays = {}
        for name in self.system.inputs:
            if name in inputs:
                value = np.broadcast_to(np.asarray(inputs[name], dtype=float), (self.steps,))
                arrays[name] = value
        if problems:
            raise ParameterError(problems)
        return arrays

    def _initial_values(self, params: SystemParams) -> dict[str, float]:
        values = {**self.system.initial_state(params), **self.system.initial_discrete_state(params)}
        return {k: float(v) for k, v in values.items()}

    def run(self, params: SystemParams | None = None, inputs: Mapping[str, object] | None = None,
            initial_state: Mapping[str, float] | None = None) -> Result:
        system = self.system
        if self.fixed_params is not None:
            if params is not None and params is not self.fixed_params:
                raise ParameterError(Problem("params", "given", "this Simulation was compiled for fixed_params; "
                                             "build one without fixed_params to vary the parameters"))
            params = self.fixed_params
        params = system.default_params() if params is None else params
        values = self._fixed_initial if self.fixed_params is not None else self._initial_values(params)
        unknown = [k for k in (initial_state or {}) if k not in system.states]
        if unknown:
            raise ParameterError([unknown_choice("initial_state", k, list(system.states)) for k in unknown])
        values = {**values, **(initial_state or {})}
        initial = np.array([float(values[k]) for k in system.states + system.discrete_states])
        table = np.asarray(self._run(params, initial, self._input_arrays(inputs or {})))
        time_s = np.append(self.time_s, self.time_s[-1] + self.step_s)
        signals = dict(zip(self.signal_names, table))
        _check_finite(signals, time_s, system.states)
        return Result(time_s, signals, {"integrator": self.method, "step_s": self.step_s, "system": system.name})


def _check_finite(signals: dict[str, np.ndarray], time_s: np.ndarray, states: tuple[str, ...]):
    for name in states:
        finite = np.isfinite(signals[name])
        if not finite.all():
            index = int(np.argmin(finite))
            raise SimulationError(f"state {name}", f"t = {time_s[index]:.6g} s", "diverged (not finite)")
