"""Simulation: compile a System once, run it for many parameter sets and inputs.

The whole run is one ``jax.jit``-compiled ``lax.scan`` of fixed steps of classical fourth-order
Runge-Kutta. External inputs are given at the step times and interpolated linearly within a step
(a step input therefore ramps over one step). After every step the components' ``update`` runs (discrete
states: sampling, events, mode switches). Parameters, initial states and inputs are arguments of
the compiled function, so new values re-use the compilation.

A run whose states stop being finite raises :class:`~enginelab.errors.SimulationError` naming the
first such state and the time.
"""

from __future__ import annotations

from collections.abc import Mapping

import jax
import jax.numpy as jnp
import numpy as np

from .errors import ParameterError, Problem, SimulationError, unknown_choice
from .results import Result
from .system import System, SystemParams


def _rk4_step(system: System, time_s, states, discrete, inputs, next_inputs, params, step_s):
    """One classical RK4 step; the inputs go linearly from ``inputs`` to ``next_inputs`` over it."""
    midpoint = jax.tree.map(lambda a, b: 0.5 * (a + b), inputs, next_inputs)

    def derivative(t, x, u):
        return system.rhs(t, {**x, **discrete}, u, params)

    def move(x, k, h):
        return jax.tree.map(lambda xi, ki: xi + h * ki, x, k)
    k1 = derivative(time_s, states, inputs)
    k2 = derivative(time_s + step_s / 2, move(states, k1, step_s / 2), midpoint)
    k3 = derivative(time_s + step_s / 2, move(states, k2, step_s / 2), midpoint)
    k4 = derivative(time_s + step_s, move(states, k3, step_s), next_inputs)
    return jax.tree.map(lambda x, a, b, c, d: x + step_s / 6 * (a + 2 * b + 2 * c + d), states, k1, k2, k3, k4)


class Simulation:
    """A System integrated with fixed RK4 steps of ``step_s`` for ``duration_s``.

    ``run(params, inputs)`` takes inputs as scalars (constant) or arrays of one value per step
    (``simulation.time_s`` gives the step times), and returns a :class:`Result` with every state
    and output at every step time and at the end.

    By default the parameters are arguments of the compiled run, so any parameter set reuses one
    compilation (sweeps, calibration, gradients). ``fixed_params`` instead compiles one parameter
    set in as constants: XLA then folds everything that depends on parameters alone, and a step
    runs many times faster (see BENCHMARKS.md), at the price of a compilation per parameter set.
    """

    def __init__(self, system: System, step_s: float, duration_s: float, fixed_params: SystemParams | None = None):
        if not step_s > 0 or not duration_s >= step_s:
            raise ParameterError([Problem("step_s", step_s, "must be > 0"),
                                  Problem("duration_s", duration_s, f"must be ≥ step_s = {step_s}")])
        self.system, self.step_s = system, float(step_s)
        self.steps = int(round(duration_s / step_s))
        self.time_s = np.arange(self.steps) * self.step_s
        self.fixed_params = fixed_params
        if fixed_params is None:
            self._run = jax.jit(self._integrate)
        else:
            self._run = jax.jit(lambda _, *args: self._integrate(fixed_params, *args))

    def _integrate(self, params, states, discrete, inputs):
        system, dt = self.system, self.step_s

        def step(carry, xs):
            x, d = carry
            t, u, u_next = xs
            record = {**x, **d, **system.output(t, {**x, **d}, u, params)}  # everything at t
            x = _rk4_step(system, t, x, d, u, u_next, params, dt)
            return system.update(t + dt, x, d, u_next, params), record
        times = jnp.asarray(self.time_s)
        next_inputs = jax.tree.map(lambda v: jnp.append(v[1:], v[-1:]), inputs)  # the last value is held
        (x, d), history = jax.lax.scan(step, (states, discrete), (times, inputs, next_inputs))
        last_inputs = jax.tree.map(lambda v: v[-1], inputs)
        final_outputs = system.output(times[-1] + dt, {**x, **d}, last_inputs, params)
        return history, {**x, **d, **final_outputs}

    def _input_arrays(self, inputs: Mapping[str, object]) -> dict[str, jax.Array]:
        problems = [Problem(name, "missing", "external input of the system; give a value or an array")
                    for name in self.system.inputs if name not in inputs]
        problems += [Problem(name, value, f"not an external input; inputs are: {', '.join(self.system.inputs)}")
                     for name, value in inputs.items() if name not in self.system.inputs]
        arrays = {}
        for name in self.system.inputs:
            if name in inputs:
                value = jnp.broadcast_to(jnp.asarray(inputs[name], dtype=float), (self.steps,))
                arrays[name] = value
        if problems:
            raise ParameterError(problems)
        return arrays

    def run(self, params: SystemParams | None = None, inputs: Mapping[str, object] | None = None,
            initial_state: Mapping[str, float] | None = None) -> Result:
        system = self.system
        if self.fixed_params is not None:
            if params is not None and params is not self.fixed_params:
                raise ParameterError(Problem("params", "given", "this Simulation was compiled for fixed_params; "
                                             "build one without fixed_params to vary the parameters"))
            params = self.fixed_params
        params = system.default_params() if params is None else params
        states = system.initial_state(params)
        unknown = [k for k in (initial_state or {}) if k not in states]
        if unknown:
            raise ParameterError([unknown_choice("initial_state", k, list(states)) for k in unknown])
        states = {k: jnp.asarray(v, dtype=float) for k, v in {**states, **(initial_state or {})}.items()}
        discrete = {k: jnp.asarray(v, dtype=float) for k, v in system.initial_discrete_state(params).items()}
        history, final = self._run(params, states, discrete, self._input_arrays(inputs or {}))
        time_s = np.append(self.time_s, self.time_s[-1] + self.step_s)
        signals = {k: np.append(np.asarray(history[k]), np.asarray(final[k])) for k in history}
        _check_finite(signals, time_s, system.states)
        return Result(time_s, signals, {"integrator": "rk4", "step_s": self.step_s, "system": system.name})


def _check_finite(signals: dict[str, np.ndarray], time_s: np.ndarray, states: tuple[str, ...]):
    for name in states:
        finite = np.isfinite(signals[name])
        if not finite.all():
            index = int(np.argmin(finite))
            raise SimulationError(f"state {name}", f"t = {time_s[index]:.6g} s", "diverged (not finite)")
