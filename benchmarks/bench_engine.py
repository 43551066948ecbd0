"""Mean-value SI engine (si-2l: throttle, manifold, air, fuel film, λ sensor, ECU with PI λ
control and film compensation, crankshaft; 7 states) at 1 ms steps: enginelab's compiled RK4
scan against real time and against scipy's solve_ivp (RK45, 1 ms output, the same compiled
right-hand side called from Python)."""

from __future__ import annotations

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
    inputs = engine.operating_point
    simulation = Simulation(engine.system, 1e-3, DURATION_S)
    result = simulation.run(engine.params, inputs)
    scan_s = best_seconds(lambda: simulation.run(engine.params, inputs), repeats=3)

    names = engine.system.states
    constant_inputs = {k: jnp.asarray(v) for k, v in inputs.items()}
    rhs = jax.jit(lambda t, x: jnp.stack([engine.system.rhs(t, dict(zip(names, x)), constant_inputs, engine.params)[n]
                                          for n in names]))
    x0 = np.array([float(engine.system.initial_state(engine.params)[n]) for n in names])
    t_eval = np.arange(0.0, DURATION_S, 1e-3)

    def scipy_run():
        return solve_ivp(lambda t, x: np.asarray(rhs(t, x)), (0.0, DURATION_S), x0, t_eval=t_eval,
                         rtol=1e-8, atol=1e-8)
    reference = scipy_run()
    speed = engine.system.states.index("crankshaft.speed_rad_s")
    assert abs(reference.y[speed, -1] - result["crankshaft.speed_rad_s"][-2]) < 1e-3 * reference.y[speed, -1]
    scipy_s = best_seconds(scipy_run, repeats=1)
    fixed = Simulation(engine.system, 1e-3, DURATION_S, fixed_params=engine.params)
    fixed_result = fixed.run(inputs=inputs)
    assert np.allclose(fixed_result["crankshaft.speed_rad_s"], result["crankshaft.speed_rad_s"], rtol=1e-9)
    fixed_s = best_seconds(lambda: fixed.run(inputs=inputs), repeats=3)
    baseline = f"scipy solve_ivp RK45 on the same compiled rhs, {scipy_s * 1e3:.0f} ms"
    return [Measurement("si-2l mean-value engine, 10 s at 1 ms steps, parameters as arguments",
                        f"{DURATION_S / scan_s:.0f}× real time ({scan_s * 1e3:.0f} ms)", baseline, scipy_s / scan_s),
            Measurement("si-2l mean-value engine, 10 s at 1 ms steps, parameters compiled in (fixed_params)",
                        f"{DURATION_S / fixed_s:.0f}× real time ({fixed_s * 1e3:.1f} ms)", baseline, scipy_s / fixed_s)]
