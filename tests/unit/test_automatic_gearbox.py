"""Clutch-to-clutch shifts of the automatic gearbox against a heavy vehicle (the body a pure
inertia, its speed nearly steady through a shift) at a steady input torque: the phases' order,
the torque phase's hand-over, the inertia phase's duration and torque, and the heat the clutches
take, in closed form."""

import numpy as np
import pytest

from enginelab.components.gearbox import ENGAGED, INERTIA_PHASE, TORQUE_PHASE, AutomaticGearbox, AutomaticGearboxParams
from enginelab.components.vehicle_body import VehicleBody, VehicleBodyParams
from enginelab.core.simulation import Simulation
from enginelab.core.system import System

STEP_S, SHIFT_AT_S, TORQUE_NM, SPEED_M_S = 1e-4, 0.1, 150.0, 15.0
GEARBOX = AutomaticGearboxParams(efficiency_frac=1.0, input_inertia_kg_m2=0.06)
BODY = VehicleBodyParams(mass_kg=1e6, initial_speed_m_s=SPEED_M_S, drag_coefficient_ratio=0.0,
                         rolling_resistance_ratio=0.0)


def _shift(from_gear, to_gear, torque_nm=TORQUE_NM):
    system = System([AutomaticGearbox("gearbox"), VehicleBody("body")],
                    connections={"gearbox.output_speed_rad_s": "body.wheel_speed_rad_s",
                                 "body.wheel_torque_nm": "gearbox.output_torque_nm",
                                 "body.reflected_inertia_kg_m2": "gearbox.reflected_inertia_kg_m2"},
                    inputs=["gearbox.gear_count", "gearbox.input_torque_nm", "body.brake_frac", "body.grade_frac"])
    simulation = Simulation(system, STEP_S, 1.0, output_step_s=STEP_S)
    gear = np.where(simulation.time_s < SHIFT_AT_S, from_gear, to_gear).astype(float)
    result = simulation.run({"gearbox": GEARBOX, "body": BODY},
                            {"gearbox.gear_count": gear, "gearbox.input_torque_nm": torque_nm, "body.brake_frac": 0.0,
                             "body.grade_frac": 0.0})
    return {name: np.asarray(result[name]) for name in result.names} | {"time_s": result.time_s}


def _phases(run):
    """(phase, start, end) of each stretch of the run."""
    phase = run["gearbox.shift_phase_count"]
    edges = [0, *(np.flatnonzero(np.diff(phase)) + 1), len(phase)]
    return [(phase[a], run["time_s"][a], run["time_s"][b - 1]) for a, b in zip(edges[:-1], edges[1:])]


def _ratio(gear):
    return float(AutomaticGearbox.overall_ratio(float(gear), GEARBOX))


@pytest.fixture(scope="module")
def upshift():
    return _shift(2.0, 3.0)


def test_an_upshift_under_drive_hands_the_torque_over_and_then_changes_the_speed(upshift):
    """The output torque falls from i_2 T to i_3 T in the torque phase; in the inertia phase the
    input's speed falls from i_2 ω_o to i_3 ω_o in ``inertia_phase_s``, and the slipping clutch
    passes T - J dω_i/dt, with dω_i/dt = (i_3 - i_2) ω_o / t_i."""
    run, (old, new) = upshift, (_ratio(2.0), _ratio(3.0))
    phases = _phases(run)
    assert [p for p, _, _ in phases] == [ENGAGED, TORQUE_PHASE, INERTIA_PHASE, ENGAGED]
    (_, _, _), (_, torque_start, torque_end), (_, inertia_start, inertia_end), _ = phases
    assert torque_end - torque_start == pytest.approx(GEARBOX.torque_phase_s, abs=2 * STEP_S)
    assert inertia_end - inertia_start == pytest.approx(GEARBOX.inertia_phase_s, rel=1e-3)
    t, output = run["time_s"], run["gearbox.output_torque_nm"]
    assert np.interp(torque_start - 0.01, t, output) == pytest.approx(old * TORQUE_NM, rel=1e-9)
    assert np.interp(torque_end, t, output) == pytest.approx(new * TORQUE_NM, rel=1e-3)
    wheel = SPEED_M_S / BODY.wheel_radius_m
    rate = (new - old) * wheel / GEARBOX.inertia_phase_s
    middle = 0.5 * (inertia_start + inertia_end)
    assert np.interp(middle, t, output) == pytest.approx(new * (TORQUE_NM - GEARBOX.input_inertia_kg_m2 * rate),
                                                         rel=1e-4)
    assert np.interp(middle, t, run["gearbox.input_speed_rad_s"]) == pytest.approx(0.5 * (old + new) * wheel, rel=5e-4)
    assert run["gearbox.input_speed_rad_s"][-1] == pytest.approx(new * run["body.wheel_speed_rad_s"][-1], rel=1e-12)


def test_the_work_put_in_becomes_kinetic_energy_and_the_clutches_heat(upshift):
    """A loss-free gearbox: ∫ T ω_i dt = ΔE_kinetic + Q. At a nearly steady output speed the slip
    falls linearly in each phase, so the heat is Q = Δi ω_o (T t_t / 2 + T_c t_i / 2), the torque
    phase's clutch carrying a share of T rising from 0 to 1 and the inertia phase's T_c throughout."""
    run, (old, new) = upshift, (_ratio(2.0), _ratio(3.0))
    work = np.trapezoid(TORQUE_NM * run["gearbox.input_speed_rad_s"], run["time_s"])
    energy = run["body.kinetic_energy_j"] + run["gearbox.input_kinetic_energy_j"]
    heat = work - (energy[-1] - energy[0])
    wheel = SPEED_M_S / BODY.wheel_radius_m
    clutch_nm = TORQUE_NM - GEARBOX.input_inertia_kg_m2 * (new - old) * wheel / GEARBOX.inertia_phase_s
    expected = (old - new) * wheel * (TORQUE_NM * GEARBOX.torque_phase_s + clutch_nm * GEARBOX.inertia_phase_s) / 2
    assert heat == pytest.approx(expected, rel=2e-3)


def test_a_downshift_under_drive_changes_the_speed_first_and_then_hands_the_torque_over():
    """Kick-down: the input speeds up to the lower gear's speed while the higher gear's clutch
    slips, passing i_3 (T - J dω_i/dt), less than before; then the torque passes to the lower gear."""
    run, (old, new) = _shift(3.0, 2.0), (_ratio(3.0), _ratio(2.0))
    phases = _phases(run)
    assert [p for p, _, _ in phases] == [ENGAGED, INERTIA_PHASE, TORQUE_PHASE, ENGAGED]
    _, (_, inertia_start, inertia_end), _, _ = phases
    wheel = SPEED_M_S / BODY.wheel_radius_m
    rate = (new - old) * wheel / GEARBOX.inertia_phase_s
    middle = 0.5 * (inertia_start + inertia_end)
    output = np.interp(middle, run["time_s"], run["gearbox.output_torque_nm"])
    assert output == pytest.approx(old * (TORQUE_NM - GEARBOX.input_inertia_kg_m2 * rate), rel=1e-4)
    assert run["gearbox.output_torque_nm"][-1] == pytest.approx(new * TORQUE_NM, rel=1e-9)


def test_an_upshift_on_the_overrun_changes_the_speed_first():
    """With the engine braking (T < 0) an upshift's clutch of the new gear cannot hold the input
    back, so the old gear's clutch slips first, and the torque is handed over at the new speed."""
    phases = [p for p, _, _ in _phases(_shift(2.0, 3.0, torque_nm=-40.0))]
    assert phases == [ENGAGED, INERTIA_PHASE, TORQUE_PHASE, ENGAGED]
