"""A vehicle through a drive cycle, forward (dynamic, with a driver) or quasi-static (backward),
and the figures a drive-cycle run is judged by.

Both modes give the same columns (:data:`COLUMNS`), one row per recorded time (forward) or per
interval of the cycle (quasi-static), so that the key figures, the tables and the plots are the
same for both. Fuel economy is given as L/100 km, US mpg and g/km of CO₂ from the fuel's density
and carbon fraction (``data/fuels.yaml``).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..assemblies.vehicle import engine_kind, vehicle_coupling
from ..core.results import Result
from ..errors import ParameterError, Problem
from ..physics.fuels import fuel as fuel_properties
from ..presets import Preset
from ..scenarios.drive_cycles import DriveCycle
from ..units import rad_s_to_rpm

#: the columns of every drive run: name -> the forward system's signal that gives it (``coupling``:
#: the converter or the clutch, :func:`enginelab.assemblies.vehicle.vehicle_coupling`)
COLUMNS = {"speed_m_s": "body.speed_m_s", "engine_speed_rad_s": "crankshaft.speed_rad_s",
           "engine_torque_nm": "engine.torque_nm", "fuel_flow_kg_s": "engine.fuel_flow_kg_s",
           "gear_count": "pcm.gear_count", "locked_frac": "coupling.locked_frac",
           "slip_speed_rad_s": "coupling.slip_speed_rad_s", "brake_force_n": "body.brake_force_n"}
#: the default step of the forward mode
FORWARD_STEP_S = 0.01
#: a forward run's energy audit that leaves more than this share of the fuel's energy unaccounted
#: for is reported: the step is too coarse for the model's fastest dynamics
AUDIT_CLOSURE_FRAC = 0.01
#: a speed error beyond this for longer than MISSED_FOR_S is a missed trace (the ±2 mph, 1 s
#: tolerance of US dynamometer tests, 40 CFR 86.115-78)
MISSED_SPEED_M_S = 2.0 * 0.44704
MISSED_FOR_S = 1.0
#: a wide-open-throttle pull (``--cycle wot``): the brakes held for WOT_HOLD_S, then the driver asks
#: for more speed than any road vehicle reaches, so that the pedal is held down, for WOT_DURATION_S
WOT_NAME, WOT_TARGET_M_S, WOT_HOLD_S, WOT_DURATION_S = "wot", 400.0 / 3.6, 1.0, 60.0
#: the acceleration times a pull reports: name -> (from, to) in km/h (Luo et al.'s 0-32 km/h of a
#: tracked vehicle; 0-100 and the passing manoeuvre 80-120 km/h of cars)
ACCELERATION_TIMES_KM_H = {"time_0_32_km_h_s": (0.0, 32.0), "time_0_100_km_h_s": (0.0, 100.0),
                           "time_80_120_km_h_s": (80.0, 120.0)}
_CO2_PER_CARBON = 44.0095 / 12.011  # molar masses of CO2 and C, g/mol (IUPAC)
_US_GALLON_M3 = 3.785411784e-3
_MILE_M = 1609.344


def _audit(fuel_j, brake_j, accessory_j, engine_kinetic_j, coupling_in_j, coupling_out_j, coupling_stored_j,
           gearbox_input_kinetic_j, wheel_j, shaft_energy_j, drive_j, road_j, brakes_j, tyre_slip_j,
           vehicle_kinetic_j, rotating_kinetic_j, shift_kinetic_j) -> dict[str, float]:
    """The audit from the work crossing each part: the engine turns fuel into brake work (less its
    losses), which feeds the accessories, the crankshaft's kinetic energy and the coupling; what
    leaves the coupling (less its losses and what its damper holds) enters the gearbox, whose
    output (less its losses and the work that sped up its input while it turned free in a shift)
    drives the wheels (through an elastic drive shaft, less its losses and the change of its
    energy) against the road load, the brakes and the tyres' slip, speeds the vehicle up (½ m v²,
    its mass alone) and its rotating parts (the wheels and the driveline reflected to them, the free
    gearbox input); ``shift_kinetic_j`` is the rotating parts' kinetic energy given up where the
    quasi-static mode changes gear or closes a clutch at once (negative: taken; forward, 0: the
    shifts are dynamics of the run). ``unaccounted_j`` is the fuel's energy less all the others:
    the model's (and the integration's) energy error."""
    terms = {"fuel_energy_j": fuel_j, "engine_loss_j": fuel_j - brake_j, "accessory_j": accessory_j,
             "engine_kinetic_j": engine_kinetic_j,
             "coupling_loss_j": coupling_in_j - coupling_out_j - coupling_stored_j,
             "gearbox_loss_j": coupling_out_j - wheel_j - gearbox_input_kinetic_j,
             "shaft_loss_j": wheel_j - drive_j - shaft_energy_j, "shaft_energy_j": shaft_energy_j,
             "road_load_j": road_j, "brakes_j": brakes_j, "tyre_slip_j": tyre_slip_j,
             "vehicle_kinetic_j": vehicle_kinetic_j, "rotating_kinetic_j": rotating_kinetic_j,
             "shift_kinetic_j": shift_kinetic_j}
    terms = {k: float(v) for k, v in terms.items()}
    return {**terms, "unaccounted_j": terms["fuel_energy_j"] - sum(v for k, v in terms.items() if k != "fuel_energy_j")}


def wide_open_throttle(duration_s: float = WOT_DURATION_S) -> DriveCycle:
    """The "cycle" of a wide-open-throttle pull from rest (see :data:`WOT_NAME`)."""
    time_s = np.arange(0.0, WOT_HOLD_S + duration_s + 1.0)
    return DriveCycle(WOT_NAME, time_s, np.where(time_s > WOT_HOLD_S, WOT_TARGET_M_S, 0.0), np.zeros_like(time_s),
                      f"wide-open-throttle pull from rest, {duration_s:g} s",
                      "enginelab: the pedal held down from rest", "MIT (part of enginelab)")


def acceleration_times_s(time_s, speed_m_s) -> dict[str, float | None]:
    """The times of :data:`ACCELERATION_TIMES_KM_H` of a pull: from the first time the speed reaches
    the lower speed to the first time it reaches the upper one (linear between the points; from
    rest: from the last instant at rest before the vehicle moves), None for a speed never reached."""
    def reached_s(speed_km_h):
        if speed_km_h <= 0.0:
            moving = np.flatnonzero(speed_m_s > 0.0)
            return None if moving.size == 0 else float(time_s[max(moving[0] - 1, 0)])
        above = np.flatnonzero(speed_m_s * 3.6 >= speed_km_h)
        if above.size == 0:
            return None
        i = above[0]
        if i == 0:
            return float(time_s[0])
        low, high = speed_m_s[i - 1] * 3.6, speed_m_s[i] * 3.6
        return float(time_s[i - 1] + (time_s[i] - time_s[i - 1]) * (speed_km_h - low) / (high - low))
    times = {}
    for name, (start_km_h, end_km_h) in ACCELERATION_TIMES_KM_H.items():
        start, end = reached_s(start_km_h), reached_s(end_km_h)
        times[name] = None if start is None or end is None else end - start
    return times


def cycle_inputs(cycle: DriveCycle, time_s: np.ndarray) -> dict[str, np.ndarray]:
    """The driver's inputs at ``time_s``: the trace's speed (linear between its points), its
    acceleration (the slope of the segment ahead) and the grade."""
    index = np.clip(np.searchsorted(cycle.time_s, time_s, side="right") - 1, 0, len(cycle.time_s) - 2)
    slope = np.diff(cycle.speed_m_s) / np.diff(cycle.time_s)
    return {"driver.target_speed_m_s": np.interp(time_s, cycle.time_s, cycle.speed_m_s),
            "driver.target_acceleration_m_s2": slope[index],
            "body.grade_frac": np.interp(time_s, cycle.time_s, cycle.grade_frac)}


@functools.lru_cache(maxsize=8)
def _simulation(system, step_s: float, duration_s: float, output_step_s: float, fixed_params: tuple | None = None):
    """The forward run's simulation of a vehicle, step and duration (and ``fixed_params``, as
    (component, Params) pairs), kept for the next run: a second run compiles nothing."""
    from ..core.simulation import Simulation

    return Simulation(system, step_s, duration_s, output_step_s=output_step_s, max_events=3,
                      fixed_params=None if fixed_params is None else dict(fixed_params))


def run_forward(vehicle: Preset, cycle: DriveCycle, params=None, step_s: float = FORWARD_STEP_S,
                output_step_s: float = 0.1, progress=None, compile_params: bool = False) -> Result:
    """The vehicle driven through the cycle by its driver, integrated with fixed steps of ``step_s``.
    ``compile_params``: the parameters compiled in as constants, which XLA folds: the run about 1.5
    times faster and compiled sooner, but compiled again for other parameters (the command line's
    choice, one run a call); otherwise a run with other parameters reuses the compilation."""
    params = vehicle.params if params is None else params
    duration = round(cycle.duration_s / step_s) * step_s
    simulation = _simulation(vehicle.system, step_s, duration, output_step_s,
                             tuple(params.items()) if compile_params else None)
    result = simulation.run(None if compile_params else params, cycle_inputs(cycle, simulation.time_s),
                            progress=progress)  # compiled in, they are the simulation's own
    coupling = vehicle_coupling(vehicle.system)
    columns = {"time_s": result.time_s, "duration_s": np.diff(result.time_s, append=result.time_s[-1]),
               "target_speed_m_s": np.interp(result.time_s, cycle.time_s, cycle.speed_m_s),
               **{name: np.asarray(result[signal.replace("coupling", coupling)]) for name, signal in COLUMNS.items()}}
    distance = float(result["body.distance_m"][-1])
    audit = _forward_audit(result, params, coupling)
    fuel_kg = audit["fuel_energy_j"] / params["audit"].lower_heating_value_j_kg
    warnings = []
    if float(result["crankshaft.stalled_frac"][-1]) > 0.5:
        warnings.append(f"the engine stalled at {float(result['crankshaft.stall_time_s'][-1]):.2f} s")
    if np.any(over := np.asarray(result["engine.overspeed_frac"]) > 0.5):
        warnings.append(f"the engine over-sped at {columns['time_s'][np.argmax(over)]:.1f} s")
    return _finished("forward", vehicle, cycle, columns, distance, fuel_kg, warnings + audit_warnings(audit, step_s),
                     audit, result.metadata)


def audit_warnings(audit: dict[str, float], step_s: float) -> list[str]:
    """A forward run's audit that leaves more than :data:`AUDIT_CLOSURE_FRAC` of the fuel's energy
    unaccounted for, said in a warning: the step is too coarse for the model's fastest dynamics."""
    if abs(audit["unaccounted_j"]) <= AUDIT_CLOSURE_FRAC * max(audit["fuel_energy_j"], 1.0):
        return []
    share = 100 * audit["unaccounted_j"] / audit["fuel_energy_j"]
    return [f"the energy audit does not close ({share:+.1f} % of the fuel's energy): the step of {step_s:g} s is "
            "too coarse for the model's fastest dynamics; run with a smaller step (--step-s)"]


def _forward_audit(result, params, coupling: str) -> dict[str, float]:
    def change(name, energy):  # an energy's change over the run, from a signal's first and last values
        values = np.asarray(result[name])
        return float(energy(values[-1]) - energy(values[0]))

    def work(name):
        return float(np.asarray(result[f"audit.{name}"])[-1])

    def same(energy):
        return energy
    damper = params[coupling].damper_stiffness_nm_rad
    # a shift's free input takes its kinetic energy from the part that carries its inertia (the body,
    # or an elastic shaft) and gives it back at synchronism: what it took and gave, less its own
    # change while free, is the shaft's, not a loss of it
    free_input_j, free_input_work_j = change("gearbox.input_kinetic_energy_j", same), work("gearbox_input_kinetic_j")
    handed_j = shaft_j = 0.0
    if "shaft.energy_j" in result.names:
        handed_j = free_input_j - free_input_work_j
        shaft_j = change("shaft.energy_j", same) + handed_j
    vehicle_j = change("body.speed_m_s", lambda v: 0.5 * params["body"].mass_kg * v ** 2)
    return _audit(work("fuel_energy_j"), work("brake_work_j"), work("accessory_work_j"),
                  change("crankshaft.speed_rad_s", lambda w: 0.5 * params["crankshaft"].inertia_kg_m2 * w ** 2),
                  work("coupling_input_work_j"), work("coupling_output_work_j"),
                  change(f"{coupling}.twist_rad", lambda twist: 0.5 * damper * twist ** 2), free_input_work_j,
                  work("wheel_work_j"), shaft_j, work("drive_work_j"), work("road_load_work_j"),
                  work("braking_work_j"), work("tyre_slip_work_j"), vehicle_j,
                  change("body.kinetic_energy_j", same) - vehicle_j + free_input_j - handed_j, 0.0)


#: a quasi-static run takes a whole multiple of this many steps, those past the cycle's end at rest
#: and cut off: every bundled cycle (1800 intervals at most) runs in one compiled program
QUASI_STATIC_STEPS = 2048
#: the shortest step a non-uniform trace is resampled onto
RESAMPLED_STEP_S = 0.01
#: the quasi-static run's signals (of :mod:`enginelab.assemblies.quasi_static`) behind its table's
#: columns (``coupling``: the converter or the clutch)
QUASI_STATIC_SIGNALS = {
    "engine_speed_rad_s": "coupling.engine_speed_rad_s", "engine_torque_nm": "engine.torque_nm",
    "fuel_flow_kg_s": "engine.fuel_flow_kg_s", "gear_count": "pcm.gear_count", "locked_frac": "coupling.locked_frac",
    "slip_speed_rad_s": "coupling.slip_speed_rad_s", "brake_force_n": "body.brake_force_n",
    "missed_frac": "engine.missed_frac", "road_load_force_n": "body.road_load_force_n",
    "rotating_inertia_kg_m2": "body.rotating_inertia_kg_m2", "accessory_power_w": "engine.accessory_power_w",
    "coupling_input_power_w": "engine.shaft_power_w", "coupling_output_power_w": "coupling.output_power_w",
    "wheel_power_w": "gearbox.output_power_w"}


def uniform_cycle(cycle: DriveCycle) -> DriveCycle:
    """The cycle on a uniform time grid: as it is if its times are evenly spaced, otherwise resampled
    onto the common step of its times (exact: the trace is linear between its points). Times that
    have no common step of at least :data:`RESAMPLED_STEP_S` are refused."""
    steps = np.diff(cycle.time_s)
    if np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
        return cycle
    ticks = (cycle.time_s - cycle.time_s[0]) / RESAMPLED_STEP_S
    off = np.flatnonzero(np.abs(ticks - np.round(ticks)) > 1e-6)
    if off.size:
        raise ParameterError(Problem(f"cycle.time_s[{off[0]}]", float(cycle.time_s[off[0]]), "a quasi-static run "
                                     "needs evenly spaced times, or times on a common step of at least "
                                     f"{RESAMPLED_STEP_S:g} s from the first (whole multiples of it), onto which the "
                                     "trace is resampled"))
    ticks = np.round(ticks).astype(np.int64)
    common = int(np.gcd.reduce(np.diff(ticks)))
    time_s = cycle.time_s[0] + np.arange(ticks[-1] // common + 1) * common * RESAMPLED_STEP_S
    return dataclasses.replace(cycle, time_s=time_s, speed_m_s=np.interp(time_s, cycle.time_s, cycle.speed_m_s),
                               grade_frac=np.interp(time_s, cycle.time_s, cycle.grade_frac))


def quasi_static_inputs(cycle: DriveCycle, steps: int) -> dict[str, np.ndarray]:
    """The backward vehicle's inputs on each interval of a uniform cycle: its mean speed, its
    acceleration, the cycle's mean grade and the distance at its middle, where the route's grade is
    read (:data:`enginelab.assemblies.quasi_static.INPUTS`); ``steps`` values, those after the
    cycle's last interval at rest."""
    duration = np.diff(cycle.time_s)
    speed = 0.5 * (cycle.speed_m_s[1:] + cycle.speed_m_s[:-1])
    driven = speed * duration
    values = {"body.speed_m_s": speed, "body.acceleration_m_s2": np.diff(cycle.speed_m_s) / duration,
              "body.grade_frac": 0.5 * (cycle.grade_frac[1:] + cycle.grade_frac[:-1]),
              "body.distance_m": np.cumsum(driven) - 0.5 * driven}
    return {name: np.concatenate([value, np.zeros(steps - len(value))]) for name, value in values.items()}


def quasi_static_steps(intervals: int) -> int:
    """The steps of a quasi-static run of a cycle of so many intervals (see :data:`QUASI_STATIC_STEPS`)."""
    return QUASI_STATIC_STEPS * -(-intervals // QUASI_STATIC_STEPS)


@functools.lru_cache(maxsize=8)
def quasi_static_simulation(system, step_s: float, steps: int, record: tuple[str, ...] | None = None):
    """The backward System of a vehicle and its Simulation for a step and a number of steps,
    recording the outputs named in ``record`` (default: those of :data:`QUASI_STATIC_SIGNALS`), kept
    for the next run: a second run compiles nothing."""
    from ..assemblies.quasi_static import backward_vehicle
    from ..core.simulation import Simulation

    backward = backward_vehicle(system, step_s)
    coupling = vehicle_coupling(system)
    if record is None:
        record = tuple(signal.replace("coupling", coupling) for signal in QUASI_STATIC_SIGNALS.values())
    return backward, Simulation(backward, step_s, steps * step_s, method="euler", record=record)


def quasi_static_table(vehicle: Preset, cycle: DriveCycle, params=None) -> dict[str, np.ndarray]:
    """The quasi-static run's table: one value per interval of the cycle (on a uniform grid,
    :func:`uniform_cycle`) of :data:`QUASI_STATIC_SIGNALS`, with its mean ``speed_m_s``, ``time_s``
    (its end) and ``duration_s``."""
    from ..assemblies.quasi_static import backward_params

    params = vehicle.params if params is None else params
    cycle = uniform_cycle(cycle)
    intervals = len(cycle.time_s) - 1
    steps = quasi_static_steps(intervals)
    step_s = float(cycle.time_s[1] - cycle.time_s[0])
    backward, simulation = quasi_static_simulation(vehicle.system, step_s, steps)
    inputs = quasi_static_inputs(cycle, steps)
    result = simulation.run(backward_params(backward, params), inputs)
    coupling = vehicle_coupling(vehicle.system)
    return {**{name: np.asarray(result[signal.replace("coupling", coupling)])[:intervals]
               for name, signal in QUASI_STATIC_SIGNALS.items()},
            "speed_m_s": inputs["body.speed_m_s"][:intervals], "time_s": cycle.time_s[1:],
            "duration_s": np.diff(cycle.time_s)}


def run_quasi_static(vehicle: Preset, cycle: DriveCycle, params=None) -> Result:
    """The powertrain worked back from the cycle (:mod:`enginelab.assemblies.quasi_static`)."""
    if cycle.name == WOT_NAME:
        raise ParameterError(Problem("mode", "quasi-static", "a wide-open-throttle pull runs forward only: the "
                                     "quasi-static mode follows a trace, and a pull has none"))
    if engine_kind(vehicle.system) == "mean-value":
        raise ParameterError(Problem("mode", "quasi-static", "a mean-value engine runs forward only: the "
                                     "quasi-static mode reads fuel from a mapped engine's map at each point"))
    params = vehicle.params if params is None else params
    table = quasi_static_table(vehicle, cycle, params)
    columns = {"time_s": table["time_s"], "duration_s": table["duration_s"], "target_speed_m_s": table["speed_m_s"],
               **{name: table[name] for name in COLUMNS}}
    distance = float(np.sum(table["speed_m_s"] * table["duration_s"]))
    fuel_kg = float(np.sum(table["fuel_flow_kg_s"] * table["duration_s"]))
    audit = quasi_static_audit(table, uniform_cycle(cycle).speed_m_s, params)
    warnings = []
    if np.any(missed := table["missed_frac"] > 0.5):
        times = table["time_s"][missed]
        warnings.append(f"the engine could not give the trace's power in {missed.sum()} intervals, from "
                        f"{times[0]:.0f} s to {times[-1]:.0f} s")
    return _finished("quasi-static", vehicle, cycle, columns, distance, fuel_kg, warnings, audit,
                     {"integrator": "euler", "step_s": float(np.min(table["duration_s"]))})


def quasi_static_audit(table: dict[str, np.ndarray], speed_m_s, params) -> dict[str, float]:
    """The energy audit (:func:`_audit`) of a quasi-static run's ``table``
    (:func:`quasi_static_table`) over a cycle of speeds ``speed_m_s`` at its
    points. The works are the powers of each interval times its duration; the kinetic energies are
    those at the cycle's points: the vehicle's ½ m (v_end² - v_start²), the rotating parts'
    ½ J ω² at the wheels' speed ω = v/r with J the inertia reflected to the wheels in the first and
    in the last interval, and at each point between two intervals of different gear or clutch
    state the jump ½ (J_before - J_after) ω² given up in the shift. On each interval the wheels'
    work at the interval's J and mean speed is ½ (m + J/r²)(v₂² - v₁²), so that these add up to it:
    the audit closes to round-off where the engine follows the trace, and misses by the work the
    engine could not give where it does not."""
    body = params["body"]
    speed_m_s, inertia = np.asarray(speed_m_s, dtype=float), table["rotating_inertia_kg_m2"]

    def work(name):
        return np.sum(table[name] * table["duration_s"])

    def rotating_j(inertia_kg_m2, speed):
        return 0.5 * inertia_kg_m2 * (speed / body.wheel_radius_m) ** 2
    power = table["engine_torque_nm"] * table["engine_speed_rad_s"]
    fuel_j = np.sum(table["fuel_flow_kg_s"] * table["duration_s"]) * params["audit"].lower_heating_value_j_kg
    return _audit(fuel_j, np.sum(power * table["duration_s"]), work("accessory_power_w"), 0.0,
                  work("coupling_input_power_w"), work("coupling_output_power_w"), 0.0, 0.0,
                  work("wheel_power_w"), 0.0, work("wheel_power_w"),  # a rigid shaft
                  np.sum(table["road_load_force_n"] * table["speed_m_s"] * table["duration_s"]),
                  np.sum(table["brake_force_n"] * table["speed_m_s"] * table["duration_s"]), 0.0,  # wheels rolling
                  0.5 * body.mass_kg * (speed_m_s[-1] ** 2 - speed_m_s[0] ** 2),
                  rotating_j(inertia[-1], speed_m_s[-1]) - rotating_j(inertia[0], speed_m_s[0]),
                  np.sum(rotating_j(inertia[:-1] - inertia[1:], speed_m_s[1:-1])))


def _finished(mode, vehicle: Preset, cycle: DriveCycle, columns, distance_m: float, fuel_kg: float,
              warnings: list[str], audit: dict[str, float], metadata: dict) -> Result:
    """A drive run's Result: its columns (SI: ``duration_s``, the time a row stands for, the step
    to the next point forward or the interval quasi-statically; ``target_speed_m_s`` and
    :data:`COLUMNS`) over ``time_s``, its key figures (None where a figure has no meaning, as fuel
    per distance when the vehicle did not move), what went wrong (a missed trace, a stall, an
    over-speed) in words, each figure without meaning in ``absent`` with why, the energy audit
    (:func:`_audit`), and the vehicle, the cycle (its name and title) and the mode that made it."""
    properties = fuel_properties(vehicle.fuel)
    volume_m3 = fuel_kg / properties.density_kg_m3
    pull = cycle.name == WOT_NAME
    error = columns["speed_m_s"] - columns["target_speed_m_s"]
    moved = distance_m > 0.0
    if not moved:
        warnings = [*warnings, "the vehicle did not move: no fuel economy"]
    kpis = {"distance_m": distance_m, "fuel_kg": fuel_kg,
            "fuel_l_100km": volume_m3 * 1e3 / (distance_m / 1e5) if moved else None,
            "fuel_economy_mpg": (distance_m / _MILE_M) / (volume_m3 / _US_GALLON_M3) if moved and fuel_kg > 0 else None,
            "co2_g_km": fuel_kg * properties.carbon_mass_frac * _CO2_PER_CARBON * 1e3 / (distance_m / 1e3)
            if moved else None,
            "trace_rms_error_m_s": None if pull else float(np.sqrt(np.mean(error ** 2))),
            "trace_max_error_m_s": None if pull else float(np.abs(error).max()),
            "shifts_count": float(np.count_nonzero(np.diff(columns["gear_count"])))}
    if pull:
        kpis |= {**acceleration_times_s(columns["time_s"], columns["speed_m_s"]),
                 "top_speed_m_s": float(np.max(columns["speed_m_s"]))}
        warnings = [*warnings, *(f"{ACCELERATION_TIMES_KM_H[k][1]:g} km/h not reached in {cycle.duration_s:g} s"
                                 for k, v in kpis.items() if k in ACCELERATION_TIMES_KM_H and v is None)]
    elif mode == "forward" and (where := _missed_at(columns["time_s"], error)):
        def point(i):  # where the trace was missed, and in which gear at what engine speed
            return (f"{columns['time_s'][i]:.0f} s (gear {columns['gear_count'][i]:.0f}, "
                    f"{rad_s_to_rpm(columns['engine_speed_rad_s'][i]):.0f} rpm)")
        warnings = [*warnings, f"trace missed (speed off by more than {MISSED_SPEED_M_S * 3.6:.1f} km/h for over "
                    f"{MISSED_FOR_S:g} s) at " + ", ".join(point(i) for i in where[:5])
                    + (f" and {len(where) - 5} more" if len(where) > 5 else "")]
    reasons = {"fuel_l_100km": "the vehicle did not move", "co2_g_km": "the vehicle did not move",
               "fuel_economy_mpg": "no fuel burnt" if moved else "the vehicle did not move",
               "trace_rms_error_m_s": "a pull follows no trace", "trace_max_error_m_s": "a pull follows no trace",
               **{name: f"{to_km_h:g} km/h not reached in {cycle.duration_s:g} s"
                  for name, (_, to_km_h) in ACCELERATION_TIMES_KM_H.items()}}
    absent = {name: reasons[name] for name, value in kpis.items() if value is None}
    return Result(columns["time_s"], {k: v for k, v in columns.items() if k != "time_s"}, metadata, kpis=kpis,
                  absent=absent, warnings=tuple(warnings), audit=audit,
                  provenance={"vehicle": vehicle.name, "cycle": cycle.name, "cycle_title": cycle.title or cycle.name,
                              "mode": mode})


def time_in_gear_s(run: Result) -> dict[int, float]:
    """The time a drive run spent in each gear."""
    durations, gears = run["duration_s"], run["gear_count"].astype(int)
    return {int(g): float(durations[gears == g].sum()) for g in np.unique(gears)}


def _missed_at(time_s: np.ndarray, error_m_s: np.ndarray) -> list[int]:
    """The start of each stretch longer than MISSED_FOR_S where the speed error exceeds MISSED_SPEED_M_S."""
    outside = np.abs(error_m_s) > MISSED_SPEED_M_S
    edges = np.flatnonzero(np.diff(np.concatenate([[0], outside.astype(int), [0]])))
    starts, ends = edges[::2], edges[1::2] - 1
    return [int(s) for s, e in zip(starts, ends) if time_s[e] - time_s[s] > MISSED_FOR_S]
