"""Drive cycles: enginelab's quasi-static mode against FASTSim 3.1 on the same vehicle, and the
forward mode against real time; all on one core (FASTSim's runs take one; with two, XLA's threads
and FASTSim's contend, and the forward run's small kernels lose more to the threads than they gain).

- Per cycle (UDDS, HWFET, WLTC 3b): one quasi-static run of ``fastsim-2012-ford-fusion`` (compiled,
  parameters as arguments) against FASTSim's own ``SimDrive`` of its bundled 2012 Ford Fusion on
  the same cycle (built and run, as a user runs it, keeping no history), the two timed in turn;
  each row states both fuels.
- Batch: 1000 variants of the vehicle (mass, drag and rolling-resistance coefficients spread) through
  WLTC 3b in one quasi-static ``Simulation.run_batch``, against a loop of FASTSim runs of variants (50 timed,
  scaled to 1000).
- Forward: WLTC 3b (1800 s) at 10 ms steps, compiled, against real time, with the parameters
  compiled in (``enginelab drive``) and as arguments (a sweep); its error is stated against the same
  run at 1 ms steps.
"""

from __future__ import annotations

import dataclasses
import os

import jax
import jax.numpy as jnp
import numpy as np

from enginelab import presets
from enginelab.analysis import drives
from enginelab.assemblies.quasi_static import backward_params
from enginelab.scenarios import drive_cycles

from harness import Measurement, best_seconds

CYCLES = {"udds": "udds.csv", "hwfet": "hwfet.csv", "wltc_class3b": None}  # FASTSim bundles no WLTC
VARIANTS, LOOPED, REPEATS = 1000, 50, 5


def _fastsim_cycle(fsim, name):
    if CYCLES[name]:
        return fsim.Cycle.from_resource(CYCLES[name])
    cycle = drive_cycles.load(name)
    return fsim.Cycle.from_dict({"time_seconds": [float(t) for t in cycle.time_s],
                                 "speed_meters_per_second": [float(v) for v in cycle.speed_m_s]})


def _fastsim_fuel_j(fsim, vehicle, cycle):
    drive = fsim.SimDrive(vehicle, cycle)
    drive.run()
    return drive.to_dict()["veh"]["pt_type"]["Conv"]["fc"]["state"]["energy_fuel_joules"]


def _fuel_j(car, cycle):
    """The quasi-static run's fuel energy as a function of the vehicle's parameters (its Simulation's
    ``solve``), and its Simulation, backward System and inputs."""
    lower_heating_value = car.params["engine"].lower_heating_value_j_kg
    intervals = len(cycle.time_s) - 1
    backward, simulation = drives.quasi_static_simulation(car.system, 1.0, drives.quasi_static_steps(intervals),
                                                          ("engine.fuel_flow_kg_s",))  # the fuel alone, as FASTSim
    inputs = drives.quasi_static_inputs(cycle, simulation.steps)

    def fuel(params):
        flow = simulation.solve(backward_params(backward, params), inputs)["engine.fuel_flow_kg_s"]
        return jnp.sum(flow[:intervals] * np.diff(cycle.time_s)) * lower_heating_value
    return fuel, (backward, simulation, inputs, intervals)


def _fastsim_vehicle(fsim, data=None):
    """FASTSim's Fusion (or a variant of its figures), keeping no history: its fastest form for fuel."""
    vehicle = fsim.Vehicle.from_resource("2012_Ford_Fusion.yaml") if data is None else fsim.Vehicle.from_dict(data)
    vehicle.set_save_interval(None)
    return vehicle


def _per_cycle(fsim, car) -> list[Measurement]:
    vehicle = _fastsim_vehicle(fsim)
    rows = []
    for name in CYCLES:
        cycle, theirs = drive_cycles.load(name), _fastsim_cycle(fsim, name)
        run = jax.jit(_fuel_j(car, cycle)[0])
        ours_j = float(run(car.params))
        fastsim_j = _fastsim_fuel_j(fsim, vehicle, theirs)
        ours_s = fastsim_s = np.inf
        for _ in range(REPEATS):  # in turn, the best of each
            ours_s = min(ours_s, best_seconds(lambda run=run: jax.block_until_ready(run(car.params)), repeats=1))
            fastsim_s = min(fastsim_s, best_seconds(lambda theirs=theirs: _fastsim_fuel_j(fsim, vehicle, theirs),
                                                    repeats=1))
        rows.append(Measurement(
            f"{name}, quasi-static, one run of fastsim-2012-ford-fusion", f"{ours_s * 1e3:.2f} ms, fuel "
            f"{ours_j / 1e6:.3f} MJ ({100 * (ours_j / fastsim_j - 1):+.2f} % against FASTSim)",
            f"FASTSim 3.1.0 SimDrive of its 2012 Ford Fusion, {fastsim_s * 1e3:.2f} ms, fuel {fastsim_j / 1e6:.3f} MJ",
            fastsim_s / ours_s))
    return rows


def _variants(rng):
    return (rng.uniform(0.85, 1.15, VARIANTS), rng.uniform(0.85, 1.15, VARIANTS), rng.uniform(0.85, 1.15, VARIANTS))


def _batch(fsim, car) -> Measurement:
    cycle, theirs = drive_cycles.load("wltc_class3b"), _fastsim_cycle(fsim, "wltc_class3b")
    mass, drag, rolling = _variants(np.random.default_rng(0))
    body = car.params["body"]

    (backward, simulation, inputs, intervals), duration_s = _fuel_j(car, cycle)[1], np.diff(cycle.time_s)
    params = backward_params(backward, car.params)
    heating = car.params["engine"].lower_heating_value_j_kg

    def varied(m, c, r):
        return dataclasses.replace(body, mass_kg=body.mass_kg * m,
                                   drag_coefficient_ratio=body.drag_coefficient_ratio * c,
                                   rolling_resistance_ratio=body.rolling_resistance_ratio * r)

    def batch():
        flow = simulation.run_batch({**params, "body": varied(mass, drag, rolling)}, inputs)["engine.fuel_flow_kg_s"]
        flow = flow[:, :intervals]
        return (flow * duration_s).sum(axis=1) * heating
    batched = batch()
    single = drives.run_quasi_static(car, cycle, {**car.params, "body": varied(mass[0], drag[0], rolling[0])})
    single = single.kpis["fuel_kg"] * heating
    assert abs(batched[0] / single - 1) < 1e-12
    base = fsim.Vehicle.from_resource("2012_Ford_Fusion.yaml").to_dict()

    def fastsim_vehicle(i):
        data = {**base, "mass_kilograms": base["mass_kilograms"] * mass[i],
                "chassis": {**base["chassis"], "drag_coef": base["chassis"]["drag_coef"] * drag[i],
                            "wheel_rr_coef": base["chassis"]["wheel_rr_coef"] * rolling[i]}}
        return _fastsim_vehicle(fsim, data)
    theirs_j = np.array([_fastsim_fuel_j(fsim, fastsim_vehicle(i), theirs) for i in range(LOOPED)])
    spread = 100 * np.abs(batched[:LOOPED] / theirs_j - 1)
    batch_s = loop_s = np.inf
    for _ in range(3):
        batch_s = min(batch_s, best_seconds(batch, repeats=1))
        loop_s = min(loop_s, best_seconds(lambda: [_fastsim_fuel_j(fsim, fastsim_vehicle(i), theirs)
                                                   for i in range(LOOPED)], repeats=1))
    loop_s *= VARIANTS / LOOPED
    return Measurement(f"wltc_class3b, {VARIANTS} variants (mass, C_D, C_r ±15 %), quasi-static, one run_batch",
                       f"{batch_s:.3f} s ({batch_s / VARIANTS * 1e3:.3f} ms a variant); fuel within "
                       f"{spread.max():.2f} % of FASTSim's on the first {LOOPED}",
                       f"a loop of FASTSim runs of the variants, {loop_s:.1f} s", loop_s / batch_s)


def _forward() -> list[Measurement]:
    """The forward run with its parameters compiled in (as ``enginelab drive`` runs it) and as
    arguments (a sweep's form), timed in turn, the best of each."""
    car = presets.load("midsize-6at", "vehicle")
    cycle = drive_cycles.load("wltc_class3b")
    reference = drives.run_forward(car, cycle, step_s=1e-3)
    forms = {"parameters compiled in, as enginelab drive runs it": True, "parameters as arguments": False}
    runs = {form: drives.run_forward(car, cycle, compile_params=compiled) for form, compiled in forms.items()}
    seconds = dict.fromkeys(forms, np.inf)  # the runs above compiled; the runs timed reuse them
    for _ in range(REPEATS):
        for form, compiled in forms.items():
            seconds[form] = min(seconds[form], best_seconds(
                lambda compiled=compiled: drives.run_forward(car, cycle, compile_params=compiled), repeats=1))
    rows = []
    for form, run in runs.items():
        fuel_error = run.kpis["fuel_kg"] / reference.kpis["fuel_kg"] - 1
        speed = np.interp(reference.time_s, run.time_s, run["speed_m_s"])
        speed_error = np.sqrt(np.mean((speed - reference["speed_m_s"]) ** 2))
        rows.append(Measurement(f"wltc_class3b, forward, midsize-6at at 10 ms steps (180 000), {form}, one core",
                                f"{seconds[form]:.2f} s; against 1 ms steps: fuel {100 * fuel_error:+.3f} %, speed "
                                f"RMS {speed_error * 3.6:.4f} km/h", f"real time, {cycle.duration_s:.0f} s",
                                cycle.duration_s / seconds[form]))
    return rows


def run() -> list[Measurement]:
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, before JAX starts its threads
    import fastsim as fsim

    car = presets.load("fastsim-2012-ford-fusion", "vehicle")
    return [*_per_cycle(fsim, car), _batch(fsim, car), *_forward()]
