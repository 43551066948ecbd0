"""ECU functions of the si-2l engine: fuel cut-off when coasting and at the speed limit, and
idle-speed control holding the speed under a load step."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.core.simulation import Simulation
from enginelab.physics import flow

CLOSED = np.radians(7.0)


@pytest.fixture(scope="module")
def engine():
    return presets.load("si-2l")


def test_fuel_is_cut_when_coasting_and_returns_with_the_throttle(engine):
    bench = presets.on_dynamometer(engine, 3000 * np.pi / 30)
    simulation, params = Simulation(bench.system, 1e-3, 3.0), bench.params
    pedal = np.where((simulation.time_s >= 1.0) & (simulation.time_s < 2.0), CLOSED, np.radians(15.0))
    result = simulation.run(params, {"idle.pedal_angle_rad": pedal, "dynamometer.set_speed_rad_s": 3000 * np.pi / 30,
                                     "injectors.battery_voltage_v": 14.0, "ecu.coolant_temperature_k": 363.0})
    t = result.time_s
    coasting = (t > 1.01) & (t < 2.0)
    assert np.all(result["ecu.fuel_cut_frac"][coasting] == 1.0)
    assert np.all(result["ecu.injection_time_s"][coasting] == 0.0)
    assert result["film.cylinder_fuel_flow_kg_s"][np.searchsorted(t, 1.99)] < 0.02 * result[
        "film.cylinder_fuel_flow_kg_s"][np.searchsorted(t, 0.99)]  # the film has evaporated
    assert result["combustion.torque_nm"][np.searchsorted(t, 1.9)] < 0.0  # the engine drags
    assert result["ecu.fuel_cut_frac"][-1] == 0.0 and result["combustion.lambda_ratio"][-1] == pytest.approx(1.0,
                                                                                                              abs=0.02)


@pytest.mark.parametrize("rpm", [2000, 3000])
def test_coasting_with_the_throttle_shut_holds_the_manifold_at_a_fraction_of_a_bar(engine, rpm):
    """Pedal released on the dynamometer: fuel is cut and the throttle holds its overrun opening.
    Below the critical pressure ratio (0.53) the throttle is choked, ṁ = C_D A p_0 Ψ*/√(R ϑ_0), so
    the steady manifold pressure is where the cylinders pump that flow away, p_m = ṁ R ϑ_m /
    (η_v V_d ω/4π): 0.15-0.35 bar at 2000-3000 rpm, as in a real engine on overrun. With the
    plate shut on its leakage alone (3e-6 m²) the same balance gives a few kPa."""
    speed = rpm * np.pi / 30
    bench = presets.on_dynamometer(engine, speed)
    inputs = {**bench.operating_point, "idle.pedal_angle_rad": CLOSED}
    simulation, throttle = Simulation(bench.system, 1e-3, 2.0), bench.params["throttle"]
    final = simulation.run(bench.params, inputs).final()
    assert final["ecu.fuel_cut_frac"] == 1.0
    assert final["manifold.pressure_pa"] < 0.53 * throttle.ambient_pressure_pa
    choked_kg_s = (throttle.discharge_coefficient_ratio * final["throttle.area_m2"] * throttle.ambient_pressure_pa
                   * float(flow.choked_flow_function(1.4)) / np.sqrt(287.05 * throttle.ambient_temperature_k))
    pumped_m3_s = final["air.volumetric_eff"] * engine.params["air"].displacement_m3 * speed / (4 * np.pi)
    balance_pa = choked_kg_s * 287.05 * final["manifold.temperature_k"] / pumped_m3_s
    assert final["manifold.pressure_pa"] == pytest.approx(balance_pa, rel=1e-3)
    assert 0.15e5 < final["manifold.pressure_pa"] < 0.35e5
    shut = {**bench.params, "idle": bench.params["idle"].replace(overrun_opening_rad=0.0)}
    assert simulation.run(shut, inputs).final()["manifold.pressure_pa"] < 0.03e5


def test_released_from_2500_rpm_the_engine_coasts_down_to_idle(engine):
    """The overrun opening shuts below the fuel cut-off speed, so that when fuel returns only the
    idle control's air is there: the speed settles at the idle speed instead of hunting."""
    target = engine.params["idle"].idle_speed_rad_s
    params = {**engine.params, "crankshaft": engine.params["crankshaft"].replace(initial_speed_rad_s=2500 * np.pi / 30)}
    result = Simulation(engine.system, 1e-3, 8.0).run(params, {**engine.idle_point, "idle.pedal_angle_rad": CLOSED})
    late = result.time_s > 6.0
    assert result["ecu.fuel_cut_frac"].max() == 1.0 and np.all(result["ecu.fuel_cut_frac"][late] == 0.0)
    assert np.all(np.abs(result["crankshaft.speed_rad_s"][late] - target) < 0.02 * target)


def test_lambda_sensor_saturates_at_its_limit_in_the_lean_exhaust_of_a_long_fuel_cut(engine):
    """Throttle closed from 1 s on at 3000 rpm: fuel is cut and the wall film dries out, so the cylinder λ
    climbs past 4 (at about 1.86 s; the evaporating film first makes it rich) towards infinity. The sensor
    reads at most its max_lambda_ratio = 4.0 and settles there: with its 50 ms delay and 0.1 s lag the
    remaining error by 3.5 s is about 3·e^(-(3.5 - 1.91)/0.1) = 4e-7."""
    bench = presets.on_dynamometer(engine, 3000 * np.pi / 30)
    simulation = Simulation(bench.system, 1e-3, 4.0)
    pedal = np.where(simulation.time_s >= 1.0, CLOSED, np.radians(15.0))
    result = simulation.run(bench.params, {"idle.pedal_angle_rad": pedal,
                                           "dynamometer.set_speed_rad_s": 3000 * np.pi / 30,
                                           "injectors.battery_voltage_v": 14.0, "ecu.coolant_temperature_k": 363.0})
    limit = bench.params["lambda_sensor"].max_lambda_ratio
    assert limit == 4.0
    late = result.time_s > 3.5
    assert np.all(result["ecu.fuel_cut_frac"][late] == 1.0)
    assert np.all(result["combustion.lambda_ratio"][late] > 1000.0)  # the exhaust is nearly pure air
    np.testing.assert_allclose(result["lambda_sensor.measured_lambda_ratio"][late], limit, rtol=1e-6)
    assert result["lambda_sensor.measured_lambda_ratio"].max() <= limit


def test_fuel_cut_holds_the_speed_limit(engine):
    params = {**engine.params, "ecu": engine.params["ecu"].replace(speed_limit_rad_s=400.0)}
    simulation = Simulation(engine.system, 1e-3, 6.0)
    result = simulation.run(params, {"idle.pedal_angle_rad": np.radians(60.0), "crankshaft.load_torque_nm": 20.0,
                                     "injectors.battery_voltage_v": 14.0, "ecu.coolant_temperature_k": 363.0})
    late = result.time_s > 3.0
    speed = result["crankshaft.speed_rad_s"][late]
    assert speed.max() < 400.0 + 15.0 and speed.min() > 400.0 - 20.0 - 15.0  # within the hysteresis band
    assert 0.0 < result["ecu.fuel_cut_frac"][late].mean() < 1.0  # fuel cycles off and on


def _idle_load_step(engine, **idle_changes):
    """Pedal released at 800 rpm; the load steps from 5 to 20 N·m at 4 s."""
    idle = engine.params["idle"].replace(**idle_changes)
    shaft = engine.params["crankshaft"].replace(initial_speed_rad_s=idle.idle_speed_rad_s)
    params = {**engine.params, "idle": idle, "crankshaft": shaft,
              "manifold": engine.params["manifold"].replace(initial_pressure_pa=0.3e5)}
    simulation = Simulation(engine.system, 1e-3, 10.0)
    load = np.where(simulation.time_s >= 4.0, 20.0, 5.0)
    return simulation.run(params, {"idle.pedal_angle_rad": CLOSED, "crankshaft.load_torque_nm": load,
                                   "injectors.battery_voltage_v": 14.0, "ecu.coolant_temperature_k": 363.0})


def test_idle_control_holds_the_speed_under_a_load_step(engine):
    """The idle controller opens the throttle to hold 800 rpm; the load step dips the speed briefly,
    then the integral action restores it."""
    target = engine.params["idle"].idle_speed_rad_s
    result = _idle_load_step(engine)
    speed, t = result["crankshaft.speed_rad_s"], result.time_s
    assert speed[np.searchsorted(t, 3.9)] == pytest.approx(target, rel=0.01)
    assert speed[t > 4.0].min() < 0.98 * target  # the load step is felt
    assert speed[-1] == pytest.approx(target, rel=0.01)
    assert result["idle.idle_opening_rad"][-1] > result["idle.idle_opening_rad"][np.searchsorted(t, 3.9)]
    assert np.all(result["idle.spark_retard_rad"] == 0.0)  # spark path off: MBT


def test_idle_spark_reserve_catches_a_load_step_faster_than_the_throttle(engine):
    """With 20° of spark reserve, advancing the spark gives torque within the step, so the speed dip
    is smaller than with the throttle alone; the reserve costs fuel at idle (lower efficiency)."""
    target, reserve = engine.params["idle"].idle_speed_rad_s, np.radians(20.0)
    throttle_only = _idle_load_step(engine)
    with_spark = _idle_load_step(engine, spark_reserve_rad=reserve, spark_gain_s=0.05)
    t, before = with_spark.time_s, np.searchsorted(with_spark.time_s, 3.9)
    assert with_spark["idle.spark_retard_rad"][before] == pytest.approx(reserve, rel=0.02)  # at idle speed
    after = t > 4.0
    assert with_spark["idle.spark_retard_rad"][after].min() < 0.5 * reserve  # advanced at once
    dip_spark = target - with_spark["crankshaft.speed_rad_s"][after].min()
    dip_throttle = target - throttle_only["crankshaft.speed_rad_s"][after].min()
    assert dip_spark < 0.8 * dip_throttle
    assert with_spark["crankshaft.speed_rad_s"][-1] == pytest.approx(target, rel=0.01)
    fuel = "film.cylinder_fuel_flow_kg_s"
    assert with_spark[fuel][before] > 1.01 * throttle_only[fuel][before]
