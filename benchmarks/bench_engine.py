"""Mean-value engines for 10 s at 1 ms steps against real time and against the same model
integrated by scipy's solve_ivp (RK45, 1 ms output) and by python-control's input_output_response,
both calling the same compiled right-hand side from Python.

The main model is idle-4, the four-state engine with ECU (idle-speed control, feed-forward
injection; states idle integral, manifold pressure, wall film, speed) under a load step from 10 to
20 N·m at 5 s. Euler's method at 1 ms stays within 0.5 % of RK4 on it (tests/integration), since
its time constants are ≥ 0.1 s. A run records either the states alone (what the baselines return)
or every component output as well. si-2l (eight states, full ECU) is timed for comparison."""

from __future__ import annotations

import control
import jax
import jax.numpy as jnp
import numpy as np
from scipy.integrate import solve_ivp

from enginelab import presets
from enginelab.simulation import Simulation

from harness import Measurement, best_seconds

DURATION_S, STEP_S = 10.0, 1e-3
LOAD = "crankshaft.load_torque_nm"


def _figure(seconds: float) -> str:
    return f"{DURATION_S / seconds:.0f}× real time ({seconds * 1e3:.1f} ms)"


def _baselines(engine, inputs, reference_speed):
    """Seconds for solve_ivp and for python-control on the model's compiled rhs (the load as input)."""
    system, params = engine.system, engine.params
    names = system.states
    held = {k: jnp.asarray(v, float) for k, v in inputs.items() if k != LOAD}
    discrete = {k: jnp.asarray(v, float) for k, v in system.initial_discrete_state(params).items()}
    rhs = jax.jit(lambda t, x, load: jnp.stack(
        [system.rhs(t, {**dict(zip(names, x)), **discrete}, {**held, LOAD: load}, params)[n] for n in names]))
    x0 = np.array([float(system.initial_state(params)[n]) for n in names])
    t_eval = np.arange(0.0, DURATION_S, STEP_S)
    load = np.broadcast_to(np.asarray(inputs[LOAD], float), t_eval.shape)
    speed = names.index("crankshaft.speed_rad_s")

    def scipy_run():
        return solve_ivp(lambda t, x: np.asarray(rhs(t, x, np.interp(t, t_eval, load))), (0.0, t_eval[-1]), x0,
                         t_eval=t_eval, rtol=1e-8, atol=1e-8).y[speed, -1]

    plant = control.nlsys(lambda t, x, u, p: np.asarray(rhs(t, x, u[0])), None, states=len(names), inputs=1,
                          outputs=len(names), name=engine.name)

    def control_run():
        return control.input_output_response(plant, t_eval, load[None, :], x0).outputs[speed, -1]
    for run in (scipy_run, control_run):
        assert abs(run() / reference_speed - 1.0) < 1e-3
    return best_seconds(scipy_run, repeats=3), best_seconds(control_run, repeats=3)


def _seconds(engine, inputs, method="rk4", fixed=True, record=None):
    simulation = Simulation(engine.system, STEP_S, DURATION_S, fixed_params=engine.params if fixed else None,
                            method=method, record=record)
    params = None if fixed else engine.params
    result = simulation.run(params, inputs)
    return best_seconds(lambda: simulation.run(params, inputs), repeats=15), result


def _rows(name: str, seconds: float, baselines: tuple[float, float], with_scipy: bool) -> list[Measurement]:
    scipy_s, control_s = baselines
    rows = [Measurement(f"{name}, vs python-control", _figure(seconds),
                        f"control.input_output_response, {control_s * 1e3:.0f} ms", control_s / seconds)]
    if with_scipy:
        rows.append(Measurement(f"{name}, vs scipy", _figure(seconds), f"solve_ivp RK45, {scipy_s * 1e3:.0f} ms",
                                scipy_s / seconds))
    return rows


#: idle-4 runs timed: (what is recorded, method, parameters compiled in, outputs recorded). "states"
#: records what the baselines return; "all outputs" adds every component output.
IDLE_RUNS = (("states", "euler", True, ()), ("all outputs", "euler", True, None), ("states", "rk4", True, ()),
             ("all outputs", "rk4", True, None), ("all outputs", "rk4", False, None))


def run() -> list[Measurement]:
    idle = presets.preset("idle-4")
    step = np.where(np.arange(int(DURATION_S / STEP_S)) * STEP_S >= 5.0, 20.0, 10.0)
    inputs = {**idle.operating_point, LOAD: step}
    timed = [(recorded, method, fixed, *_seconds(idle, inputs, method, fixed, record))
             for recorded, method, fixed, record in IDLE_RUNS]
    baselines = _baselines(idle, inputs, timed[0][4]["crankshaft.speed_rad_s"][-2])
    rows = []
    for recorded, method, fixed, seconds, _ in timed:
        name = (f"idle-4 (4 states, ECU), 10 s at 1 ms, load step, {'RK4' if method == 'rk4' else 'Euler'}, "
                f"{recorded}, parameters {'compiled in' if fixed else 'as arguments'}")
        rows += _rows(name, seconds, baselines, with_scipy=recorded == "states")

    si = presets.preset("si-2l")
    si_s, si_result = _seconds(si, si.operating_point)
    si_baselines = _baselines(si, si.operating_point, si_result["crankshaft.speed_rad_s"][-2])
    return rows + _rows("si-2l (8 states, full ECU), 10 s at 1 ms, RK4, all outputs, parameters compiled in",
                        si_s, si_baselines, with_scipy=True)
