"""A vehicle through drive cycles: the forward mode follows the trace, and the forward and
quasi-static modes agree on fuel; the quasi-static mode batches over vehicles."""

import dataclasses

import jax
import numpy as np
import pytest

from enginelab import presets
from enginelab.analysis import drives
from enginelab.assemblies.quasi_static import backward_params
from enginelab.errors import ParameterError
from enginelab.scenarios import drive_cycles


@pytest.fixture(scope="module")
def car():
    return presets.load("midsize-6at", "vehicle")


@pytest.fixture(scope="module")
def forward_runs(car):
    """The forward run on each cycle, made once (each cycle's length compiles a simulation of its own)."""
    runs = {}

    def run(name):
        if name not in runs:
            runs[name] = drives.run_forward(car, drive_cycles.load(name))
        return runs[name]
    return run


@pytest.fixture(scope="module")
def both_modes(car, forward_runs):
    """WLTC class 3b, the longest and most transient bundled cycle (one forward compilation; the
    quasi-static mode's agreement with FASTSim on the others is in test_fastsim_fusion.py)."""
    return forward_runs("wltc_class3b"), drives.run_quasi_static(car, drive_cycles.load("wltc_class3b"))


def test_forward_and_quasi_static_agree_on_fuel_within_two_percent(both_modes):
    forward, backward = both_modes
    assert forward.kpis["fuel_kg"] == pytest.approx(backward.kpis["fuel_kg"], rel=0.02)
    assert forward.kpis["fuel_kg"] != backward.kpis["fuel_kg"]  # two models, not one number twice


def test_the_energy_audit_closes_and_its_losses_are_losses(both_modes):
    """Fuel = engine, converter and gearbox losses + accessories + road load + brakes + the change
    of kinetic energy: within 0.5 % of the fuel's energy forward (the 10 ms step's error), to
    round-off quasi-statically (its terms are one balance)."""
    forward, backward = both_modes
    for run, tolerance in ((forward, 5e-3), (backward, 1e-9)):
        audit, fuel = run.audit, run.audit["fuel_energy_j"]
        assert abs(audit["unaccounted_j"]) < tolerance * fuel
        assert min(audit["engine_loss_j"], audit["coupling_loss_j"], audit["gearbox_loss_j"], audit["brakes_j"]) > 0.0
        assert 0.05 * fuel < audit["road_load_j"] < 0.5 * fuel  # a car's engine turns a fifth or so into road work


#: the quasi-static audit's closure: its terms are one balance, so only round-off remains
QUASI_STATIC_CLOSURE_FRAC = 1e-9


def _udds_table(car):
    cycle = drive_cycles.load("udds")
    return cycle, drives.quasi_static_table(car, cycle)


def test_the_quasi_static_audit_gives_each_energy_its_own_term_on_udds(car):
    """UDDS starts and ends at rest: the vehicle's kinetic energy ½ m v² and the rotating parts'
    ½ J ω² change by nothing. What the rotating parts lose where the gear changes at once is a term
    of its own, and a gain over the cycle: a car upshifts at higher speeds than it downshifts (the
    schedule's hysteresis), and a shift gives up or takes ½ ΔJ (v/r)². The audit closes to
    round-off, the engine following the trace throughout."""
    cycle, table = _udds_table(car)
    run = drives.run_quasi_static(car, cycle)
    audit, fuel = run.audit, run.audit["fuel_energy_j"]
    assert cycle.speed_m_s[0] == cycle.speed_m_s[-1] == 0.0
    assert audit["vehicle_kinetic_j"] == 0.0 and audit["rotating_kinetic_j"] == 0.0
    assert 0.0 < audit["shift_kinetic_j"] < 0.01 * fuel
    assert run.warnings == () and abs(audit["unaccounted_j"]) < QUASI_STATIC_CLOSURE_FRAC * fuel


def test_the_quasi_static_vehicle_kinetic_energy_is_half_m_v_squared_of_a_cycle_ending_in_motion(car):
    full = drive_cycles.load("udds")
    end = int(np.argmax(full.speed_m_s > 15.0)) + 1  # the cycle cut where the car first passes 54 km/h
    cycle = dataclasses.replace(full, time_s=full.time_s[:end], speed_m_s=full.speed_m_s[:end],
                                grade_frac=full.grade_frac[:end])
    audit = drives.run_quasi_static(car, cycle).audit
    speed = cycle.speed_m_s[-1]
    assert audit["vehicle_kinetic_j"] == pytest.approx(0.5 * car.params["body"].mass_kg * speed ** 2, rel=1e-12)
    assert audit["rotating_kinetic_j"] > 0.0  # the wheels and the engine now turn
    assert abs(audit["unaccounted_j"]) < QUASI_STATIC_CLOSURE_FRAC * audit["fuel_energy_j"]


@pytest.mark.parametrize("omitted", ["rotating_inertia_kg_m2", "brake_force_n"])
def test_a_quasi_static_audit_with_a_term_left_out_does_not_close(car, omitted):
    """The residual can fail: with the rotating parts' inertia, or the brakes' force, left out of
    the audit (the wheels' work still carries them), the audit misses by the shifts' or the
    brakes' energy, far beyond its round-off closure."""
    cycle, table = _udds_table(car)
    fuel = drives.quasi_static_audit(table, cycle.speed_m_s, car.params)["fuel_energy_j"]
    short = drives.quasi_static_audit({**table, omitted: 0.0 * table[omitted]}, cycle.speed_m_s, car.params)
    assert abs(short["unaccounted_j"]) > 1e-3 * fuel > QUASI_STATIC_CLOSURE_FRAC * fuel


def test_the_driver_follows_the_trace_without_stalling(both_modes):
    forward, _ = both_modes
    c = {"time_s": forward.time_s, **forward.signals}
    assert forward.warnings == ()  # no missed trace, stall or over-speed
    assert forward.kpis["trace_rms_error_m_s"] < 0.5 / 3.6
    trace = drive_cycles.load(forward.provenance["cycle"])
    assert forward.kpis["distance_m"] == pytest.approx(trace.distance_m, rel=2e-3)
    assert np.all(c["speed_m_s"] >= 0.0) and np.all(c["engine_speed_rad_s"] > 600 * np.pi / 30)
    top = c["gear_count"] == 6
    assert np.mean(c["locked_frac"][top]) > 0.9  # the lock-up clutch closes in top gear


def test_a_car_at_rest_is_held_by_its_brakes(forward_runs):
    run = forward_runs("wltc_class3b")
    c = {"time_s": run.time_s, **run.signals}
    idle = c["time_s"] < 11.0  # WLTC 3b stands for its first 11 s
    assert np.all(c["speed_m_s"][idle] == 0.0)
    assert c["fuel_flow_kg_s"][idle].min() > 0.0  # the engine idles against the converter


def _quasi_static_run(car, cycle):
    """The backward System's Simulation for the cycle, its inputs and a function of the fuel (kg) of
    a run's Result: what drives.run_quasi_static runs."""
    backward, simulation = drives.quasi_static_simulation(car.system, 1.0, drives.QUASI_STATIC_STEPS)
    inputs = drives.quasi_static_inputs(cycle, drives.QUASI_STATIC_STEPS)
    intervals = len(cycle.time_s) - 1

    def fuel_kg(result):
        return (result["engine.fuel_flow_kg_s"][..., :intervals] * np.diff(cycle.time_s)).sum(axis=-1)
    return backward, simulation, inputs, fuel_kg


def test_quasi_static_batches_over_vehicles_as_single_runs(car):
    """The core's run_batch over three masses gives each its single run's fuel."""
    cycle = drive_cycles.load("udds")
    backward, simulation, inputs, fuel_kg = _quasi_static_run(car, cycle)
    masses = np.array([1200.0, 1500.0, 1800.0])
    params = backward_params(backward, car.params)
    batch = fuel_kg(simulation.run_batch({**params, "body": params["body"].replace(mass_kg=masses)}, inputs))
    singles = [drives.run_quasi_static(car, cycle, {**car.params, "body": car.params["body"].replace(mass_kg=m)})
               for m in masses]
    assert batch == pytest.approx([run.kpis["fuel_kg"] for run in singles], rel=1e-12)
    assert batch[0] < batch[1] < batch[2]  # a heavier car burns more


def test_the_gradient_of_the_quasi_static_fuel_by_the_mass_matches_central_differences(car):
    """jax.grad through Simulation.solve (the converter's steady point differentiated implicitly
    through its bisection) against central differences of the fuel over the start of WLTC 3b."""
    full = drive_cycles.load("wltc_class3b")
    cycle = dataclasses.replace(full, time_s=full.time_s[:301], speed_m_s=full.speed_m_s[:301],
                                grade_frac=full.grade_frac[:301])
    backward, simulation, inputs, fuel_kg = _quasi_static_run(car, cycle)
    params = backward_params(backward, car.params)

    def fuel(mass_kg):
        return fuel_kg(simulation.solve({**params, "body": params["body"].replace(mass_kg=mass_kg)}, inputs))
    mass, step = params["body"].mass_kg, 0.1
    gradient = float(jax.jit(jax.grad(fuel))(mass))
    central = (float(fuel(mass + step)) - float(fuel(mass - step))) / (2 * step)
    assert gradient > 0.0  # a heavier car burns more
    assert gradient == pytest.approx(central, rel=1e-6)


def test_a_climb_on_the_route_costs_the_potential_energy_of_its_height(car):
    """HWFET with the route climbing 4 % after its first 5 km: the road load's work grows by
    m g h, h = sin(atan 0.04) x (the distance past 5 km) (the rolling resistance's change on
    the normal force, C_r (cos θ - 1), is 1e-5 of it)."""
    cycle = drive_cycles.load("hwfet")
    hill = {**car.params, "body": car.params["body"].replace(grade_distance_m=(0.0, 5000.0, 5000.001, 1e5),
                                                             grade_profile_frac=(0.0, 0.0, 0.04, 0.04))}
    flat, climbing = drives.run_quasi_static(car, cycle), drives.run_quasi_static(car, cycle, hill)
    height_m = np.sin(np.arctan(0.04)) * (flat.kpis["distance_m"] - 5000.0)
    potential_j = car.params["body"].mass_kg * 9.80665 * height_m
    assert climbing.audit["road_load_j"] - flat.audit["road_load_j"] == pytest.approx(potential_j, rel=5e-3)
    assert climbing.kpis["fuel_kg"] > flat.kpis["fuel_kg"] + potential_j / 43.44e6  # at least the height's fuel


def test_a_car_too_heavy_for_its_engine_misses_the_trace_and_says_where(car, forward_runs):
    """Five times the mass on WLTC class 3b: the engine at full load cannot give the accelerations,
    and the warning names the times, the gears and the engine speeds where the speed fell behind."""
    forward_runs("wltc_class3b")  # compiled once for the cycle: this run changes parameters only
    heavy = {**car.params, "body": car.params["body"].replace(mass_kg=7500.0)}
    run = drives.run_forward(car, drive_cycles.load("wltc_class3b"), heavy)
    missed = [w for w in run.warnings if w.startswith("trace missed")]
    assert len(missed) == 1 and "(gear " in missed[0] and " rpm)" in missed[0]
    assert run.kpis["trace_max_error_m_s"] > drives.MISSED_SPEED_M_S
    assert run.kpis["fuel_kg"] > forward_runs("wltc_class3b").kpis["fuel_kg"]


def test_a_trace_at_uneven_times_runs_as_the_same_trace_on_its_common_grid(car):
    """The trace is linear between its points, so UDDS's first 300 s given at every second point
    (and every point near the start) is the same trace as on its 1 s grid where those points lie
    on the lines between; resampled onto the common step, it runs as that."""
    full = drive_cycles.load("udds")
    keep = np.r_[0:40, 40:301:2]
    linear = np.interp(full.time_s[:301], full.time_s[keep], full.speed_m_s[keep])
    uneven = dataclasses.replace(full, time_s=full.time_s[keep], speed_m_s=full.speed_m_s[keep],
                                 grade_frac=full.grade_frac[keep])
    even = dataclasses.replace(full, time_s=full.time_s[:301], speed_m_s=linear, grade_frac=full.grade_frac[:301])
    resampled, reference = drives.run_quasi_static(car, uneven), drives.run_quasi_static(car, even)
    assert len(resampled.time_s) == 300
    assert resampled.kpis["fuel_kg"] == pytest.approx(reference.kpis["fuel_kg"], rel=1e-12)
    assert resampled.kpis["distance_m"] == pytest.approx(uneven.distance_m, rel=1e-12)


def test_a_trace_whose_times_have_no_common_step_is_refused_by_name(car):
    cycle = drive_cycles.load("udds")
    odd = dataclasses.replace(cycle, time_s=np.r_[cycle.time_s[:5], cycle.time_s[5:] + 0.003])
    with pytest.raises(ParameterError, match=r"cycle\.time_s\[5\] = 5\.003: a quasi-static run needs evenly spaced"):
        drives.run_quasi_static(car, odd)
