"""The crank-angle single-zone cylinder: cycles per second once compiled, against scipy's solve_ivp
on a numba transcription of the same model at equal error; an engine map; Cantera's detailed-
chemistry engine for context.

The cycle: si-2l's cylinder at 2000 rpm and 0.6 bar, one cycle from its settled state at -360°.
Errors are the largest deviation of the pressure over the cycle from a tight reference (DOP853 at
rtol 1e-12 on the numba right-hand side, split where the right-hand side jumps: inlet valve
closing, where the IVC values are latched and Woschni's C_1 changes, the ignition angle, where the
start of combustion is latched from the motored state, the start of combustion, where C_2 applies,
and exhaust valve opening), relative to the peak pressure. enginelab's error is
that of RK4 at 1 °CA across those jumps.
"""

from __future__ import annotations

import math
import time

import jax
import jax.numpy as jnp
import numpy as np
from bench_engine import TOLERANCES, _alternate
from scipy.integrate import solve_ivp

from enginelab.analysis import cylinder_maps
from enginelab.components import cylinder_cycle as cc
from enginelab.presets.cylinders import cylinder_preset

import handwritten_cylinder as hc
from harness import Measurement

STEPS = 720
BATCH = 100
REFERENCE_RTOL = 1e-12


def _cycle_problem():
    chosen = cylinder_preset("si-2l")
    model, p, c = chosen.model, chosen.params, chosen.conditions
    _, history, latches, _ = cc.run_cycles(model, p, c, 4, STEPS)
    integrals = jnp.asarray([cc.STATES.index(name) for name in cc.INTEGRALS])
    start = (history[-1].at[integrals].set(0.0), latches[-1])  # the settled state, its integrals from zero
    angles = cc.CYCLE_START_RAD + cc.CYCLE_ANGLE_RAD / STEPS * jnp.arange(STEPS + 1)
    return chosen, start, angles


def _pressure(model, p, angles, history):
    return np.asarray(jax.vmap(lambda a, x: cc.pressure_pa(model, p, a, x))(angles, history))


def _scipy_cycle(v, fresh, burned, x0, latched0, angles, method, rtol):
    """One cycle by solve_ivp, split at IVC (latching there), the start of combustion and EVO; the
    states at ``angles`` (dense output)."""
    def rates(a, x, latched):
        return hc.rhs(a, x, latched, v, fresh, burned)
    scale = np.maximum(np.abs(np.asarray(x0)), 1e-9)
    scale[:3] = [1e-4, 1e-4, 300.0]
    out = np.empty((len(angles), len(cc.STATES)))

    def run(first, last, x, latched):
        solution = solve_ivp(rates, (first, last), x, method=method, rtol=rtol, atol=rtol * scale,
                             dense_output=True, args=(latched,))
        inside = (angles >= first) & (angles <= last)
        out[inside] = solution.sol(angles[inside]).T
        return solution.y[:, -1]
    latched = np.asarray(latched0, float)
    x = run(angles[0], v[hc.IVC], np.asarray(x0, float), latched)
    x, latched = hc.latch(v[hc.IVC], x, latched, v, fresh, burned)
    x = run(v[hc.IVC], v[hc.IGNITION], x, latched)
    # the delay at the motored state of the ignition angle, reached exactly
    latched[4] = hc.start_of_combustion(x[13], hc._geometry(v[hc.IGNITION], v)[0], latched, v, fresh, burned)
    for first, last in ((v[hc.IGNITION], latched[4]), (latched[4], v[hc.EVO]), (v[hc.EVO], angles[-1])):
        x = run(first, last, x, latched)
    return out


def _cycles(chosen, start, angles) -> list[Measurement]:
    model, p, c = chosen.model, chosen.params, chosen.conditions
    one = jax.jit(lambda s: cc.integrate(model, p, c, *s, cc.CYCLE_START_RAD, STEPS, STEPS)[1])
    batch = jax.jit(jax.vmap(lambda s: cc.integrate(model, p, c, *s, cc.CYCLE_START_RAD, STEPS, STEPS)[1]))
    many = jax.tree.map(lambda v: jnp.broadcast_to(v, (BATCH, *v.shape)), start)
    ours = np.asarray(one(start))
    batch(many).block_until_ready()
    v, fresh, burned = hc.parameters(model, p, c)
    x0, latched0 = np.asarray(start[0]), np.asarray(start[1])
    grid = np.asarray(angles)
    reference = _scipy_cycle(v, fresh, burned, x0, latched0, grid, "DOP853", REFERENCE_RTOL)
    peak = _pressure(model, p, angles, reference).max()

    def error(history):
        return float(np.max(np.abs(_pressure(model, p, angles, jnp.asarray(history))
                                   - _pressure(model, p, angles, reference))) / peak)
    ours_error = error(ours)
    residual = cc.simulate(model, p, c, steps_per_cycle=STEPS).kpis["first_law_residual_frac"]
    limit, _ = hc.rk4_cycle(x0, latched0, grid[0], STEPS, v, fresh, burned)
    rows = []
    single_s, limit_s = _alternate(lambda: one(start).block_until_ready(),
                                   lambda: hc.rk4_cycle(x0, latched0, grid[0], STEPS, v, fresh, burned), repeats=20)
    batch_s = min(_timed(lambda: batch(many).block_until_ready()) for _ in range(5))
    for method in ("RK45", "LSODA", "DOP853"):
        rtol = next((r for r in TOLERANCES if error(_scipy_cycle(v, fresh, burned, x0, latched0, grid, method, r))
                     <= ours_error), None)
        if rtol is None:
            continue
        baseline_error = error(_scipy_cycle(v, fresh, burned, x0, latched0, grid, method, rtol))
        candidate_s, baseline_s = _alternate(lambda: one(start).block_until_ready(),
                                             lambda m=method, r=rtol: _scipy_cycle(v, fresh, burned, x0, latched0,
                                                                                   grid, m, r), repeats=5)
        rows.append(Measurement(f"si-2l cylinder, one cycle at 1 °CA (RK4, {len(cc.STATES)} states), vs solve_ivp "
                                f"{method} at equal error",
                                f"{candidate_s * 1e3:.2f} ms ({1 / candidate_s:.0f} cycles/s), "
                                f"error {ours_error:.1e}, first-law residual {residual:.1e}",
                                f"solve_ivp {method} rtol {rtol:.0e} (numba rhs), {baseline_s * 1e3:.1f} ms, error "
                                f"{baseline_error:.1e}", baseline_s / candidate_s))
    rows.append(Measurement(f"si-2l cylinder, {BATCH} cycles in one vmapped call at 1 °CA",
                            f"{batch_s * 1e3:.1f} ms ({BATCH / batch_s:.0f} cycles/s)",
                            f"the same cycle one at a time, {single_s * 1e3:.2f} ms each", single_s * BATCH / batch_s))
    rows.append(Measurement("si-2l cylinder, one cycle at 1 °CA: limit row", f"{single_s * 1e3:.2f} ms, error "
                            f"{ours_error:.1e}", f"hand-written numba RK4 loop, {limit_s * 1e3:.2f} ms, error "
                            f"{error(limit):.1e}", limit_s / single_s))
    return rows


def _timed(action) -> float:
    start = time.perf_counter()
    action()
    return time.perf_counter() - start


def _map(chosen) -> list[Measurement]:
    speeds = np.linspace(1000.0, 6000.0, 20) * math.pi / 30
    loads = np.linspace(0.3e5, 1.0e5, 20)
    small = cylinder_maps.cylinder_map(chosen, speeds[:2], loads)  # compiles the 20-wide batch
    del small
    seconds = min(_timed(lambda: cylinder_maps.cylinder_map(chosen, speeds, loads)) for _ in range(2))
    cylinder_maps.cylinder_map(chosen, speeds[:2], loads, math.radians(8.0))
    targeted = _timed(lambda: cylinder_maps.cylinder_map(chosen, speeds, loads, math.radians(8.0)))
    return [Measurement("si-2l 20 × 20 map (speed × intake pressure), its periodic cycle a point, at 1 °CA",
                        f"{seconds:.2f} s", "the issue's goal of 10 s", 10.0 / seconds),
            Measurement("si-2l 20 × 20 map at CA50 = 8°, the ignition trimmed with the periodic cycle",
                        f"{targeted:.2f} s", "the issue's goal of 10 s", 10.0 / targeted)]


def run() -> list[Measurement]:
    chosen, start, angles = _cycle_problem()
    return [*_cycles(chosen, start, angles), *_map(chosen), *_cantera()]


def _cantera() -> list[Measurement]:
    """Cantera's reactor network with detailed chemistry (the n-dodecane mechanism it ships), set up
    as its engine example describes: 3000 rpm, 0.5 L, ε = 20, bore 83 mm, inlet 1.3 bar and 300 K,
    outlet 1.2 bar, 3.2e-5 kg of fuel injected from 350° to 365° (TDC at 360°), inlet valve from
    -18° to 198°, exhaust valve from 522° to 18°, valves of coefficient 1e-6: seconds per cycle,
    for context (its chemistry is what costs)."""
    try:
        import cantera as ct
    except ImportError:
        return []
    speed, volume_h, ratio, bore = 3000 * math.pi / 30, 0.5e-3, 20.0, 0.083
    area = math.pi * bore ** 2 / 4
    stroke = volume_h / area
    mechanism = "nDodecane_Reitz.yaml"
    gas = ct.Solution(mechanism, "nDodecane_IG")
    gas.TPX = 300.0, 1.3e5, "O2:1, N2:3.76"
    inlet = ct.Reservoir(gas, clone=True)
    gas.TPX = 300.0, 1.2e5, "O2:1, N2:3.76"
    outlet = ct.Reservoir(gas, clone=True)
    gas.TPX = 300.0, 600e5, "c12h26:1"
    injector_gas = ct.Reservoir(gas, clone=True)
    gas.TPX = 300.0, 1.2e5, "O2:1, N2:3.76"
    cylinder = ct.IdealGasReactor(gas, clone=True)
    cylinder.volume = volume_h / (ratio - 1.0)

    def angle_deg(t):
        return math.degrees(speed * t) % 720.0

    def open_between(opens, closes):
        return lambda t: 1.0 if (angle_deg(t) - opens) % 720.0 < (closes - opens) % 720.0 else 0.0
    inlet_valve = ct.Valve(inlet, cylinder, K=1e-6)
    inlet_valve.time_function = open_between(-18.0, 198.0)
    exhaust_valve = ct.Valve(cylinder, outlet, K=1e-6)
    exhaust_valve.time_function = open_between(522.0, 18.0)
    injector = ct.MassFlowController(injector_gas, cylinder)
    injector.mass_flow_rate = lambda t: 3.2e-5 / (math.radians(15.0) / speed) if 350.0 <= angle_deg(t) < 365.0 \
        else 0.0
    ct.Wall(outlet, cylinder, A=area, velocity=lambda t: -stroke / 2 * speed * math.sin(speed * t))
    network = ct.ReactorNet([cylinder])
    network.rtol, network.atol = 1e-12, 1e-16
    cycle_s = 4 * math.pi / speed
    began = time.perf_counter()
    for step in range(1, 721):
        network.advance(step * cycle_s / 720)
    seconds = time.perf_counter() - began
    return [Measurement("context: Cantera's engine (reactor network, detailed n-dodecane chemistry, 3000 rpm), "
                        "one cycle", f"{seconds:.2f} s per cycle", "not the same model: detailed chemistry",
                        float("nan"))]


if __name__ == "__main__":
    for m in run():
        print(m)
