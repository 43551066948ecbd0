"""Mean-value engines for 10 s at 1 ms steps, at equal accuracy against the best baselines.

Every row states its error: the largest deviation of engine speed and manifold pressure over the
run, each relative to its largest value, from a tight reference — scipy's DOP853 at rtol 1e-12
(tighter than every tolerance a baseline is tried at) on the same equations, split where the inputs
change slope (enginelab's inputs are linear within a step, so a load step ramps over one step).

The baselines get their best form: the equations transcribed by hand into numba
(``handwritten_idle4.py``, ``handwritten_si2l.py``; checked here against enginelab to rounding), so
that ``solve_ivp`` and python-control call a compiled right-hand side for ~1 µs instead of a
JAX function for 10 µs; ``solve_ivp`` split at the input's knots, with the method (RK45, DOP853,
LSODA) and the loosest tolerance that reach enginelab's error; and, as the limit of a fixed-step
run, the hand-written numba loop of idle-4's Euler and RK4 steps. enginelab and each baseline are
timed alternately in one process, the best of the same number of repeats.

idle-4 (four states, ECU) runs under a load step from 10 to 20 N·m at 5 s, si-2l (eight states,
full ECU) at its operating point and with the pedal stepped 5° up and back every second; both
record their states at every step."""

from __future__ import annotations

import time

import control
import numpy as np
from scipy.integrate import solve_ivp

from enginelab import presets
from enginelab.core.simulation import Simulation

import handwritten_idle4
import handwritten_si2l
from harness import Measurement

DURATION_S, STEP_S, REPEATS = 10.0, 1e-3, 9
SPEED, PRESSURE, LOAD = "crankshaft.speed_rad_s", "manifold.pressure_pa", "crankshaft.load_torque_nm"
#: solve_ivp's relative tolerances tried, loosest first, for the baseline at enginelab's error
TOLERANCES = 10.0 ** -np.arange(3.0, 11.5, 0.5)
#: the reference: DOP853 at this relative tolerance
REFERENCE_RTOL = 1e-12


def _alternate(candidate, baseline, repeats: int = REPEATS) -> tuple[float, float]:
    """Best wall times of ``candidate`` and ``baseline`` run in turn, ``repeats`` times each."""
    best = [np.inf, np.inf]
    for _ in range(repeats):
        for i, action in enumerate((candidate, baseline)):
            start = time.perf_counter()
            action()
            best[i] = min(best[i], time.perf_counter() - start)
    return best[0], best[1]


class _Problem:
    """One engine run as an ODE for scipy: a numba right-hand side ``rhs(t, x, u)`` with the
    varying input ``u`` (a number, or a vector where ``input_values`` has a column per input)
    piecewise linear in time, the recorded times and the tight reference."""

    def __init__(self, rhs, x0, time_s, input_values, speed: int, pressure: int, scale, step_s: float = STEP_S):
        self.rhs, self.x0, self.speed, self.pressure, self.scale = rhs, x0, speed, pressure, scale
        self.output_time_s = np.append(time_s, time_s[-1] + step_s)
        self.time_s, self.input_values = time_s, input_values
        columns = np.reshape(input_values, (len(time_s), -1))
        knots = np.flatnonzero((np.diff(columns, 2, axis=0) != 0.0).any(axis=1)) + 1  # where a slope changes
        self.knots = np.unique(np.concatenate(([0.0], time_s[knots], [self.output_time_s[-1]])))
        self.reference = self.solve("DOP853", REFERENCE_RTOL)

    def _inputs_at(self, time_s: float):
        columns = np.reshape(self.input_values, (len(self.time_s), -1))
        values = np.array([np.interp(time_s, self.time_s, column) for column in columns.T])
        return values if np.ndim(self.input_values) == 2 else values[0]

    def solve(self, method: str, rtol: float) -> np.ndarray:
        """The states at the recorded times, segment by segment between the input's knots (absolute
        tolerances: ``rtol`` times each state's scale)."""
        atol = rtol * self.scale
        states, x = [self.x0[None, :]], self.x0
        for start, end in zip(self.knots[:-1], self.knots[1:]):
            u0, u1 = self._inputs_at(start), self._inputs_at(end)
            slope = (u1 - u0) / (end - start)
            t_eval = self.output_time_s[(self.output_time_s > start) & (self.output_time_s <= end)]
            solution = solve_ivp(lambda t, y, start=start, u0=u0, slope=slope: self.rhs(t, y, u0 + slope * (t - start)),
                                 (start, end), x, method=method, t_eval=t_eval, rtol=rtol, atol=atol)
            states.append(solution.y.T)
            x = solution.y[:, -1]
        return np.concatenate(states)

    def error(self, states: np.ndarray) -> float:
        """Largest deviation of speed and manifold pressure from the reference, relative to their largest values."""
        return max(np.max(np.abs(states[:, i] - self.reference[:, i])) / np.max(np.abs(self.reference[:, i]))
                   for i in (self.speed, self.pressure))

    def tuned(self, target: float):
        """The fastest solve_ivp at an error ≤ ``target``: (label, run, error)."""
        options = []
        for method in ("RK45", "DOP853", "LSODA"):
            for rtol in TOLERANCES:
                error = self.error(self.solve(method, rtol))
                if error <= target:
                    run = lambda method=method, rtol=rtol: self.solve(method, rtol)  # noqa: E731
                    start = time.perf_counter()
                    run()
                    options.append((time.perf_counter() - start, f"solve_ivp {method} rtol {rtol:.0e}", run, error))
                    break
        if not options:
            raise RuntimeError(f"solve_ivp reaches no error below {target:.1e}")
        _, label, run, error = min(options, key=lambda option: option[0])
        return label, run, error


def _states(result, names) -> np.ndarray:
    return np.stack([np.asarray(result[name]) for name in names], axis=1)


def _row(name, seconds, error, baseline_label, baseline_seconds, baseline_error) -> Measurement:
    return Measurement(name, f"{seconds * 1e3:.2f} ms, error {error:.1e}",
                       f"{baseline_label}, {baseline_seconds * 1e3:.2f} ms, error {baseline_error:.1e}",
                       baseline_seconds / seconds)


def _idle() -> list[Measurement]:
    engine = presets.load("idle-4")
    names = handwritten_idle4.STATES
    assert engine.system.states == names, "handwritten_idle4 no longer matches idle-4's states"
    p = handwritten_idle4.parameters(engine.params, engine.operating_point)
    pedal, battery = p[handwritten_idle4.RUN_PEDAL_ANGLE_RAD], p[handwritten_idle4.RUN_BATTERY_VOLTAGE_V]
    x0 = handwritten_idle4.initial_state(engine.params)
    time_s = np.arange(int(round(DURATION_S / STEP_S))) * STEP_S
    load = np.where(time_s >= 5.0, 20.0, 10.0)
    inputs = {**engine.operating_point, LOAD: load}
    first = _states(Simulation(engine.system, STEP_S, DURATION_S, record=()).run(engine.params, inputs), names)
    problem = _Problem(lambda t, x, u: handwritten_idle4.rhs(t, x, pedal, u, battery, p), x0, time_s, load,
                       names.index(SPEED), names.index(PRESSURE), np.max(np.abs(first), axis=0))
    rows = []
    for method, loop in (("euler", handwritten_idle4.euler), ("rk4", handwritten_idle4.rk4)):
        compiled = Simulation(engine.system, STEP_S, DURATION_S, fixed_params=engine.params, method=method, record=())

        def ours(compiled=compiled):
            return compiled.run(None, inputs)

        def limit(loop=loop):
            return loop(x0, load, STEP_S, p)
        states = _states(ours(), names)
        assert np.max(np.abs(limit() - states) / np.max(np.abs(states), axis=0)) < 1e-12, "numba and enginelab differ"
        error = problem.error(states)
        name = f"idle-4, 10 s at 1 ms, load step, {'RK4' if method == 'rk4' else 'Euler'}, parameters compiled in"
        ours_s, limit_s = _alternate(ours, limit)
        rows.append(_row(f"{name}, vs the limit", ours_s, error, "hand-written numba loop", limit_s, error))
        baseline, solve, baseline_error = problem.tuned(error)
        ours_s, baseline_s = _alternate(ours, solve)
        rows.append(_row(f"{name}, vs scipy at equal error", ours_s, error, f"{baseline} (numba rhs)", baseline_s,
                         baseline_error))
        if method == "euler":  # python-control interpolates the load itself, unsplit: RK4's error is out of reach
            rows.append(_python_control(ours, problem, error, pedal, battery, p))
        else:
            as_arguments = Simulation(engine.system, STEP_S, DURATION_S, method=method, record=())

            def prepared(as_arguments=as_arguments):
                return as_arguments.run(engine.params, inputs)
            args_s, ours_s = _alternate(prepared, ours)
            rows.append(_row("idle-4, 10 s at 1 ms, load step, RK4, parameters as arguments (prepared)", args_s,
                             problem.error(_states(prepared(), names)), "parameters compiled in", ours_s, error))
    return rows


def _python_control(ours, problem, error, pedal, battery, p) -> Measurement:
    """input_output_response on the numba rhs with its default method (RK45), at the loosest
    tolerance that reaches enginelab's error."""
    plant = control.nlsys(lambda t, x, u, _: handwritten_idle4.rhs(t, x, pedal, u[0], battery, p), None,
                          states=len(problem.x0), inputs=1, outputs=len(problem.x0), name="idle-4")
    times, load = problem.output_time_s, np.append(problem.input_values, problem.input_values[-1])

    def response(rtol):
        return control.input_output_response(plant, times, load[None, :], problem.x0, solve_ivp_kwargs={
            "rtol": rtol, "atol": rtol * problem.scale}).states.T
    rtol = next(rtol for rtol in TOLERANCES if problem.error(response(rtol)) <= error)
    ours_s, baseline_s = _alternate(ours, lambda: response(rtol), repeats=3)
    return _row("idle-4, 10 s at 1 ms, load step, Euler, parameters compiled in, vs python-control at equal error",
                ours_s, error, f"control.input_output_response RK45 rtol {rtol:.0e} (numba rhs)", baseline_s,
                problem.error(response(rtol)))


def _si() -> list[Measurement]:
    engine = presets.load("si-2l")
    names = handwritten_si2l.STATE_NAMES
    assert engine.system.states == names, "handwritten_si2l no longer matches si-2l's states"
    p = handwritten_si2l.parameters(engine.params)
    point = engine.operating_point
    pedal, _, battery, coolant = (float(point[name]) for name in handwritten_si2l.INPUT_NAMES)
    cut = float(engine.system.initial_discrete_state(engine.params)["ecu.fuel_cut_frac"])
    x0 = np.array([float(engine.system.initial_state(engine.params)[name]) for name in names])
    time_s = np.arange(int(round(DURATION_S / STEP_S))) * STEP_S
    load = np.full(time_s.shape, float(point[LOAD]))
    problem = _Problem(lambda t, x, u: handwritten_si2l.rhs(t, x, pedal, u, battery, coolant, cut, p), x0, time_s,
                       load, names.index(SPEED), names.index(PRESSURE), handwritten_si2l.STATE_SCALES)
    compiled = Simulation(engine.system, STEP_S, DURATION_S, fixed_params=engine.params, record=())

    def ours():
        return compiled.run(None, point)

    def limit():
        return handwritten_si2l.rk4(x0, time_s.size, STEP_S, pedal, load[0], battery, coolant, cut, p)
    result = ours()
    assert np.all(result["ecu.fuel_cut_frac"] == cut), "the fuel cut-off acted: the baseline holds it"
    states = _states(result, names)
    assert np.max(np.abs(limit() - states) / handwritten_si2l.STATE_SCALES) < 1e-9, "numba and enginelab differ"
    error = problem.error(states)
    baseline, solve, baseline_error = problem.tuned(error)
    name = "si-2l, 10 s at 1 ms, operating point, RK4"
    ours_s, limit_s = _alternate(ours, limit)
    rows = [_row(f"{name}, parameters compiled in, vs the limit", ours_s, error, "hand-written numba loop", limit_s,
                 error)]
    ours_s, baseline_s = _alternate(ours, solve)
    rows.append(_row(f"{name}, parameters compiled in, vs scipy at equal error", ours_s, error,
                     f"{baseline} (numba rhs)", baseline_s, baseline_error))
    limit_s, baseline_s = _alternate(limit, solve)  # what any fixed step of 1 ms could reach against it
    rows.append(_row(f"{name}, the hand-written numba loop (the limit), vs scipy at equal error", limit_s, error,
                     f"{baseline} (numba rhs)", baseline_s, baseline_error))
    as_arguments = Simulation(engine.system, STEP_S, DURATION_S, record=())
    args_s, ours_s = _alternate(lambda: as_arguments.run(engine.params, point), ours)
    rows.append(_row(f"{name}, parameters as arguments (prepared)", args_s,
                     problem.error(_states(as_arguments.run(engine.params, point), names)),
                     "parameters compiled in", ours_s, error))
    # a transient: the pedal 5° up and back every second (solve_ivp split at each of its knots)
    pedal_steps = pedal + np.radians(5.0) * (np.floor(time_s) % 2)
    transient = _Problem(lambda t, x, u: handwritten_si2l.rhs(t, x, u, load[0], battery, coolant, cut, p), x0,
                         time_s, pedal_steps, names.index(SPEED), names.index(PRESSURE), handwritten_si2l.STATE_SCALES)
    stepped = {**point, handwritten_si2l.INPUT_NAMES[0]: pedal_steps}

    def ours_stepped():
        return compiled.run(None, stepped)
    result = ours_stepped()
    assert np.all(result["ecu.fuel_cut_frac"] == cut), "the fuel cut-off acted: the baseline holds it"
    error = transient.error(_states(result, names))
    baseline, solve, baseline_error = transient.tuned(error)
    ours_s, baseline_s = _alternate(ours_stepped, solve)
    rows.append(_row("si-2l, 10 s at 1 ms, pedal 5° up and back every second, RK4, parameters compiled in, vs scipy "
                     "at equal error", ours_s, error, f"{baseline} (numba rhs)", baseline_s, baseline_error))
    return rows


def run() -> list[Measurement]:
    return _idle() + _si()
