"""Mean-value SI engine (si-2l: electronic throttle with idle control, manifold, air, fuel film,
λ sensor, ECU with PI λ control and film compensation, crankshaft; 8 states) for 10 s at 1 ms
steps: enginelab's compiled RK4 scan against real time, against scipy's solve_ivp (RK45, 1 ms
output) and against python-control's input_output_response, both on the same compiled
right-hand side called from Python. The ECU's discrete fuel cut-off is held at its initial value
for the two baselines (it does not act in this run)."""

from __future__ import annotations

import control
import jax
import jax.numpy as jnp
import numpy as np
from scipy.integrate import solve_ivp

from enginelab import presets
from enginelab.simulation import Simulation

from harness import Measurement, best_seconds

DURATION_S = 10.0


def run() -> list[Measurement]:
    engine = presets.preset("si-2l")
    system, params, inputs = engine.system, engine.params, engine.operating_point
    simulation = Simulation(system, 1e-3, DURATION_S)
    result = simulation.run(params, inputs)
    scan_s = best_seconds(lambda: simulation.run(params, inputs), repeats=3)
    fixed = Simulation(system, 1e-3, DURATION_S, fixed_params=params)
    assert np.allclose(fixed.run(inputs=inputs)["crankshaft.speed_rad_s"], result["crankshaft.speed_rad_s"], rtol=1e-9)
    fixed_s = best_seconds(lambda: fixed.run(inputs=inputs), repeats=3)

    names = system.states
    held = {**{k: jnp.asarray(v) for k, v in inputs.items()}}
    discrete = {k: jnp.asarray(v, float) for k, v in system.initial_discrete_state(params).items()}
    rhs = jax.jit(lambda t, x: jnp.stack([system.rhs(t, {**dict(zip(names, x)), **discrete}, held, params)[n]
                                          for n in names]))
    x0 = np.array([float(system.initial_state(params)[n]) for n in names])
    t_eval = np.arange(0.0, DURATION_S, 1e-3)
    speed = names.index("crankshaft.speed_rad_s")

    def scipy_run():
        return solve_ivp(lambda t, x: np.asarray(rhs(t, x)), (0.0, DURATION_S), x0, t_eval=t_eval,
                         rtol=1e-8, atol=1e-8)
    assert abs(scipy_run().y[speed, -1] / result["crankshaft.speed_rad_s"][-2] - 1.0) < 1e-3
    scipy_s = best_seconds(scipy_run, repeats=1)

    plant = control.nlsys(lambda t, x, u, p: np.asarray(rhs(t, x)), None, states=len(names), inputs=0,
                          outputs=len(names), name="si-2l")

    def control_run():
        return control.input_output_response(plant, t_eval, 0.0, x0)
    assert abs(control_run().outputs[speed, -1] / result["crankshaft.speed_rad_s"][-2] - 1.0) < 1e-3
    control_s = best_seconds(control_run, repeats=1)

    def figure(seconds):
        return f"{DURATION_S / seconds:.0f}× real time ({seconds * 1e3:.0f} ms)"
    return [
        Measurement("si-2l engine, 10 s at 1 ms, parameters as arguments, vs scipy", figure(scan_s),
                    f"solve_ivp RK45, {scipy_s * 1e3:.0f} ms", scipy_s / scan_s),
        Measurement("si-2l engine, 10 s at 1 ms, parameters as arguments, vs python-control", figure(scan_s),
                    f"control.input_output_response, {control_s * 1e3:.0f} ms", control_s / scan_s),
        Measurement("si-2l engine, 10 s at 1 ms, parameters compiled in (fixed_params), vs scipy", figure(fixed_s),
                    f"solve_ivp RK45, {scipy_s * 1e3:.0f} ms", scipy_s / fixed_s),
    ]
