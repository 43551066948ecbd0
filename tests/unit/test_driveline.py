"""Driveline physics: gearbox (Luo eq. 5-6), torque converter characteristics, shift schedule and
the mapped engine's torque and fuel."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from enginelab.physics import driveline, engine_map, shifting
from enginelab.physics.interpolation import bilinear, curve

NODES = (0.0, 0.5, 0.9, 1.0)
CAPACITY = (4e-3, 3.5e-3, 2e-3, 0.0)
TORQUE_RATIO = (2.0, 1.5, 1.0, 1.0)


def test_gearbox_passes_power_less_its_losses_in_either_direction():
    ratio, eff = 3.0, 0.9
    driving = driveline.gearbox_output_torque_nm(100.0, 0.0, ratio, eff, 0.0)
    coasting = driveline.gearbox_output_torque_nm(-100.0, 0.0, ratio, eff, 0.0)
    speed_out = 50.0
    speed_in = driveline.gearbox_input_speed_rad_s(speed_out, ratio)
    assert float(driving) * speed_out == pytest.approx(eff * 100.0 * speed_in)  # power out = η × power in
    assert -100.0 * speed_in == pytest.approx(eff * float(coasting) * speed_out)  # the engine gets η of the wheels'
    # the input inertia's torque J dN_i/dt is taken off before the ratio (eq. 5)
    assert float(driveline.gearbox_output_torque_nm(100.0, 20.0, ratio, 1.0, 0.5)) == pytest.approx(3.0 * 90.0)


def test_converter_stall_multiplies_torque_and_coupling_carries_none():
    pump, turbine = driveline.converter_torques_nm(200.0, 0.0, NODES, CAPACITY, TORQUE_RATIO)
    assert float(pump) == pytest.approx(4e-3 * 200.0 ** 2) and float(turbine) == pytest.approx(2.0 * float(pump))
    pump, turbine = driveline.converter_torques_nm(200.0, 200.0, NODES, CAPACITY, TORQUE_RATIO)
    assert float(pump) == 0.0 and float(turbine) == 0.0


def test_converter_reverses_when_the_wheels_drive_the_engine():
    pump, turbine = driveline.converter_torques_nm(100.0, 200.0, NODES, CAPACITY, TORQUE_RATIO)
    # ν' = 0.5 seen from the turbine, which now pumps: both torques brake the turbine and drive the engine
    assert float(pump) == pytest.approx(-3.5e-3 * 200.0 ** 2) and float(turbine) == pytest.approx(float(pump))


def test_converter_efficiency_is_never_above_one():
    pumps = np.full(50, 250.0)
    turbines = np.linspace(0.0, 249.0, 50)
    pump, turbine = driveline.converter_torques_nm(pumps, turbines, NODES, CAPACITY, TORQUE_RATIO)
    efficiency = np.asarray(turbine) * turbines / (np.asarray(pump) * pumps)
    assert np.all(efficiency <= 1.0 + 1e-12) and efficiency[0] == 0.0


def test_shift_schedule_steps_one_gear_with_hysteresis():
    light, full = (4.0, 7.0, 10.0), (8.0, 14.0, 20.0)

    def next_gear(gear, speed, pedal):
        return float(shifting.scheduled_gear_count(jnp.asarray(gear), speed, pedal, light, full, 1.0))
    assert next_gear(1.0, 5.0, 0.0) == 2.0  # past 4 m/s at a light pedal
    assert next_gear(1.0, 5.0, 1.0) == 1.0  # at full pedal not before 8 m/s
    assert next_gear(2.0, 3.5, 0.0) == 2.0  # inside the hysteresis band (down below 3 m/s)
    assert next_gear(2.0, 2.9, 0.0) == 1.0
    assert next_gear(4.0, 50.0, 0.0) == 4.0  # the top gear stays
    assert next_gear(1.0, 50.0, 0.0) == 2.0  # one gear a sample


def test_a_schedule_with_one_speed_per_shift_shifts_there_whatever_the_pedal():
    """Manual shifting at given speeds (15, 35, 50 km/h): the pedal moves no shift point."""
    at = tuple(v / 3.6 for v in (15.0, 35.0, 50.0))
    for pedal in (0.0, 0.5, 1.0):
        gears = [float(shifting.scheduled_gear_count(jnp.asarray(gear), speed / 3.6, pedal, at, at, 0.5))
                 for gear, speed in ((1.0, 14.9), (1.0, 15.1), (2.0, 35.1), (3.0, 49.9), (3.0, 50.1))]
        assert gears == [1.0, 2.0, 3.0, 3.0, 4.0]


def test_tables_interpolate_linearly_and_hold_at_their_ends():
    assert float(curve(1.5, (1.0, 2.0, 4.0), (10.0, 20.0, 0.0))) == pytest.approx(15.0)
    assert float(curve(9.0, (1.0, 2.0, 4.0), (10.0, 20.0, 0.0))) == 0.0
    table = ((0.0, 1.0), (2.0, 5.0))
    assert float(bilinear(0.5, 0.5, (0.0, 1.0), (0.0, 1.0), table)) == pytest.approx(2.0)
    assert float(jax.grad(lambda x: bilinear(x, 0.5, (0.0, 1.0), (0.0, 1.0), table))(0.3)) == pytest.approx(3.0)


def test_pedal_and_torque_demand_are_inverse():
    full, motoring = 180.0, -20.0
    for pedal in (0.0, 0.25, 1.0):
        torque = engine_map.torque_demand_nm(pedal, full, motoring)
        assert float(engine_map.pedal_for_torque_frac(torque, full, motoring)) == pytest.approx(pedal)
    assert float(engine_map.pedal_for_torque_frac(500.0, full, motoring)) == 1.0


def test_efficiency_curve_engine_burns_power_over_efficiency():
    fractions, efficiencies = (0.0, 0.5, 1.0), (0.1, 0.35, 0.3)
    fuel = engine_map.fuel_power_from_efficiency_w(50e3, 100e3, fractions, efficiencies, 0.0)
    assert float(fuel) == pytest.approx(50e3 / 0.35)
    assert float(engine_map.fuel_power_from_efficiency_w(-5e3, 100e3, fractions, efficiencies, 800.0)) == 800.0


def test_a_friction_clutch_locks_when_the_slip_is_gone_and_keeps_the_angular_momentum():
    """Two free shafts joined by a clutch carrying T: the slip falls at T (1/J_a + 1/J_b), so that
    it locks at t = Δω_0 / (T (1/J_a + 1/J_b)) = 0.225 s; the clutch's torque is internal, so J_a ω_a +
    J_b ω_b holds throughout (to round-off: Runge-Kutta keeps linear invariants), and the locked
    shafts end at the common speed (J_a ω_a + J_b ω_b) / (J_a + J_b) = 87.5 rad/s."""
    from enginelab.components.clutch import FrictionClutch
    from enginelab.components.crankshaft import Crankshaft
    from enginelab.core.simulation import Simulation
    from enginelab.core.system import System

    system = System([Crankshaft("a"), Crankshaft("b"), FrictionClutch("clutch")],
                    connections={"a.load_torque_nm": "clutch.torque_nm", "b.engine_torque_nm": "clutch.torque_nm",
                                 "clutch.input_speed_rad_s": "a.speed_rad_s",
                                 "clutch.output_speed_rad_s": "b.speed_rad_s"},
                    inputs=("a.engine_torque_nm", "b.load_torque_nm", "clutch.command_frac"))
    params = system.params_from_dict({"a": {"inertia_kg_m2": 0.2, "initial_speed_rad_s": 200.0},
                                      "b": {"inertia_kg_m2": 0.6, "initial_speed_rad_s": 50.0},
                                      "clutch": {"capacity_nm": 100.0}})
    result = Simulation(system, 1e-3, 1.0).run(params, {"a.engine_torque_nm": 0.0, "b.load_torque_nm": 0.0,
                                                       "clutch.command_frac": 1.0})
    lock_s = 150.0 / (100.0 * (1 / 0.2 + 1 / 0.6))
    first_locked = result.time_s[np.flatnonzero(np.asarray(result["clutch.locked_frac"]) == 1.0)[0]]
    assert lock_s == pytest.approx(0.225) and first_locked - 1e-3 < lock_s <= first_locked
    momentum = 0.2 * np.asarray(result["a.speed_rad_s"]) + 0.6 * np.asarray(result["b.speed_rad_s"])
    np.testing.assert_allclose(momentum, 0.2 * 200.0 + 0.6 * 50.0, rtol=1e-12)
    assert float(result["a.speed_rad_s"][-1]) == pytest.approx(87.5, abs=1e-6)
    assert float(result["b.speed_rad_s"][-1]) == pytest.approx(87.5, abs=1e-6)
