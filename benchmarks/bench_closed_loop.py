"""A speed-controlled engine in closed loop for 10 s: enginelab's run against python-control's
``input_output_response`` on the same loop, at equal accuracy.

The loop: si-2l (eight states) trimmed at 1500 rpm and 40 N·m, the H-infinity mixed-sensitivity
controller designed on its exact linearisation (:func:`enginelab.control.speed_control.hinf_design`,
residualised to order 4) and the electronic throttle with its travel and rate limits
(:class:`enginelab.components.controllers.ThrottleActuator`); 14 states. The test: +100 rpm at
1 s, +40 N·m at 4 s, +200 rpm at 7 s (the larger step of ``enginelab control speed`` would close
the throttle on its overshoot and cut the fuel, which the transcription holds off).

The baseline gets its best form: the loop's right-hand side in numba, the engine from
``handwritten_si2l.py`` and the controller and throttle transcribed here, called by
``control.input_output_response`` with the method and the loosest tolerance that reach enginelab's
error. Errors are the largest deviation of speed and manifold pressure from a tight reference
(DOP853 at rtol 1e-12 on the same right-hand side, split where the inputs change slope), relative
to their largest values. enginelab's fixed steps do not locate the moments the throttle's rate
limit takes hold or lets go (the H-infinity controller's feed-through sends its command far past
the travel at each set-speed step), and that sets its error: 1.8e-3 at 1 ms.
"""

from __future__ import annotations

import control
import numba
import numpy as np
from bench_engine import TOLERANCES, _alternate, _Problem, _row

from enginelab import presets
from enginelab.control import speed_control
from enginelab.core.simulation import Simulation

import handwritten_si2l
from harness import Measurement

DURATION_S, STEP_S = 10.0, 1e-3
SPEED_RAD_S, LOAD_NM = 1500 * np.pi / 30, 40.0
TEST = speed_control.SpeedTest(large_step_rad_s=200 * np.pi / 30, duration_s=DURATION_S, step_s=STEP_S,
                               output_step_s=STEP_S)


@numba.njit
def loop_rhs(t, x, set_speed_rad_s, load_torque_nm, battery_voltage_v, coolant_temperature_k, fuel_cut_frac, p,
             a, b, c, d, gain, command0, tau, low, high, rate):
    """The closed loop's rates: the engine (handwritten_si2l.rhs) with its pedal the throttle's
    angle; the controller x' = A x + B e + L w, u = u_0 + C x + D e (e = ω_set - ω, w the
    limitation); the throttle y' = clip((clip(u, y_min, y_max) - y)/τ, ±r) and its free twin."""
    n = a.shape[0]
    engine, state, angle, free = x[:8], x[8:8 + n], x[8 + n], x[9 + n]
    error = set_speed_rad_s - engine[7]
    command = command0 + c @ state + d * error
    rates = np.empty_like(x)
    rates[:8] = handwritten_si2l.rhs(t, engine, angle, load_torque_nm, battery_voltage_v, coolant_temperature_k,
                                     fuel_cut_frac, p)
    rates[8:8 + n] = a @ state + b * error + gain * (angle - free)
    rates[8 + n] = min(max((min(max(command, low), high) - angle) / tau, -rate), rate)
    rates[9 + n] = (command - free) / tau
    return rates


def run() -> list[Measurement]:
    engine = presets.load("si-2l")
    plant = speed_control.speed_plant(engine, engine.params, SPEED_RAD_S, LOAD_NM)
    design = speed_control.hinf_design(plant)
    system, params = speed_control.closed_loop(engine, engine.params, design, plant)
    simulation = Simulation(system, STEP_S, DURATION_S, fixed_params=params, record=())
    inputs = {**{k: v for k, v in engine.operating_point.items() if k in system.inputs},
              **TEST.inputs(simulation.time_s, plant.operating_point, plant)}
    start = plant.operating_point.states

    def ours():
        return simulation.run(None, inputs, initial_state=start)
    result = ours()
    assert np.all(result["ecu.fuel_cut_frac"] == 0) and np.all(result["crankshaft.stalled_frac"] == 0), \
        "the fuel cut-off or the stall acted: the transcription has neither"
    k, actuator = params["speed_control"], params["throttle_actuator"]
    a, c = np.array(k.state_matrix_per_s), np.array(k.output_gain_ratio)
    b, gain = np.array(k.error_gain_ratio), np.array(k.antiwindup_gain_per_s)
    names = handwritten_si2l.STATE_NAMES
    x0 = np.concatenate([[start[name] for name in names], np.zeros(a.shape[0]),
                         [actuator.initial_angle_rad, actuator.initial_angle_rad]])
    point = engine.operating_point
    battery, coolant = point["injectors.battery_voltage_v"], point["ecu.coolant_temperature_k"]
    p = handwritten_si2l.parameters(engine.params)
    constants = (p, a, b, c, float(k.feedthrough_s), gain, float(k.operating_command_rad),
                 float(actuator.time_constant_s), float(actuator.min_angle_rad), float(actuator.max_angle_rad),
                 float(actuator.max_rate_rad_s))

    def rhs(t, x, u):
        return loop_rhs(t, x, u[0], u[1], battery, coolant, 0.0, *constants)
    varying = np.stack([inputs["speed_control.set_speed_rad_s"], inputs["crankshaft.load_torque_nm"]], axis=1)
    scale = np.concatenate([handwritten_si2l.STATE_SCALES, np.full(a.shape[0] + 2, 1.0)])
    problem = _Problem(rhs, x0, simulation.time_s, varying, names.index("crankshaft.speed_rad_s"),
                       names.index("manifold.pressure_pa"), scale, STEP_S)
    states = np.stack([np.asarray(result[name]) for name in names], axis=1)
    error = problem.error(np.concatenate([states, np.zeros((len(states), scale.size - len(names)))], axis=1))

    loop = control.nlsys(lambda t, x, u, _: rhs(t, x, u), None, states=x0.size, inputs=2, outputs=x0.size)
    times = problem.output_time_s
    values = np.concatenate([varying, varying[-1:]]).T

    def response(method, rtol):
        return control.input_output_response(loop, times, values, x0, solve_ivp_method=method, solve_ivp_kwargs={
            "rtol": rtol, "atol": rtol * scale}).states.T
    rows = []
    for method in ("LSODA", "RK45"):
        rtol = next((r for r in TOLERANCES if problem.error(response(method, r)) <= error), None)
        if rtol is None:
            continue
        ours_s, baseline_s = _alternate(ours, lambda method=method, rtol=rtol: response(method, rtol), repeats=3)
        rows.append(_row(f"si-2l with its H-infinity speed controller and throttle limits, 10 s at 1 ms, RK4, "
                         f"14 states, vs python-control at equal error ({method})", ours_s, error,
                         f"control.input_output_response {method} rtol {rtol:.0e} (numba rhs)", baseline_s,
                         problem.error(response(method, rtol))))
    return rows


if __name__ == "__main__":
    for m in run():
        print(m)
