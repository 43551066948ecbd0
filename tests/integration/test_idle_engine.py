"""The four-state idle engine (idle-4) with the Guzzella & Onder-style parameter set: its air path
gives the set's values worked by hand, the idle controller holds the speed, and Euler's method at 1 ms
agrees with RK4 because every time constant is far longer than the step."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.core.simulation import Simulation


@pytest.fixture(scope="module")
def engine():
    return presets.load("idle-4")


@pytest.fixture(scope="module")
def load_step(engine):
    """10 N·m, stepping to 20 N·m at 5 s, with RK4 and with Euler."""
    runs = {}
    for method in ("rk4", "euler"):
        simulation = Simulation(engine.system, 1e-3, 10.0, method=method)
        load = np.where(simulation.time_s >= 5.0, 20.0, 10.0)
        runs[method] = simulation.run(engine.params, {**engine.operating_point, "crankshaft.load_torque_nm": load})
    return runs


def test_four_states(engine):
    """Guzzella & Onder's four states and no other (the idle integral, the manifold pressure of an
    isothermal manifold, the wall film's mass, the speed): a model with another state in place of
    one of these (an adiabatic manifold's temperature, a λ sensor's lag) is a different model."""
    assert set(engine.system.states) == {"idle.speed_error_integral_rad", "manifold.pressure_pa",
                                         "film.film_mass_kg", "crankshaft.speed_rad_s"}
    assert len(engine.system.states) == 4 and not engine.system.discrete_states


def test_the_air_path_gives_the_parameter_sets_values_worked_by_hand(engine):
    """At ω = 83.78 rad/s (800 rpm), p_m = 0.35 bar, 298 K: λ_lω = 0.6 + 0.002·83.78 = 0.76756 and
    λ_lp = 1.1 - 0.1·(1/0.35)^(1/1.35) = 1.1 - 0.1·2.176341 = 0.882366, so η_v = 0.677269 and
    ṁ = η_v p_m V_d ω/(4π R ϑ) = 0.677269·0.35e5·2.48e-3·83.78/(4π·287·298) = 4.5826e-3 kg/s. With no
    residual gas to expand (p_m = p_e = 1 bar) η_v = λ_lω. Throttle at 10°: α0 + α1·10° = 3e-6 + 6e-5 m²."""
    air, throttle = engine.system.components["air"], engine.system.components["throttle"]
    point = {"speed_rad_s": 83.78, "manifold_pressure_pa": 0.35e5, "manifold_temperature_k": 298.0}
    out = air.output(0.0, {}, point, engine.params["air"])
    assert float(out["volumetric_eff"]) == pytest.approx(0.677269, rel=1e-5)
    assert float(out["air_flow_kg_s"]) == pytest.approx(4.5826e-3, rel=1e-4)
    unthrottled = air.output(0.0, {}, {**point, "manifold_pressure_pa": 1.0e5}, engine.params["air"])
    assert float(unthrottled["volumetric_eff"]) == pytest.approx(0.76756, rel=1e-12)
    area = throttle.output(0.0, {}, {**point, "angle_rad": np.radians(10.0)}, engine.params["throttle"])["area_m2"]
    assert float(area) == pytest.approx(6.3e-5, rel=1e-4)  # the file's α1 = 3.4377e-4 m²/rad is 6e-6 per degree


def test_the_simulated_air_path_is_the_air_path_components_at_the_simulated_state(engine, load_step):
    """The assembled engine feeds its air path the simulated speed, pressure and angle (wiring, not formulas)."""
    result = load_step["rk4"]
    i = np.searchsorted(result.time_s, 4.9)
    point = {"speed_rad_s": result["crankshaft.speed_rad_s"][i],
             "manifold_pressure_pa": result["manifold.pressure_pa"][i],
             "manifold_temperature_k": result["manifold.temperature_k"][i]}
    out = engine.system.components["air"].output(0.0, {}, point, engine.params["air"])
    assert result["air.volumetric_eff"][i] == pytest.approx(float(out["volumetric_eff"]), rel=1e-12)
    angle = {**point, "angle_rad": result["idle.throttle_angle_rad"][i]}
    area = engine.system.components["throttle"].output(0.0, {}, angle, engine.params["throttle"])["area_m2"]
    assert result["throttle.area_m2"][i] == pytest.approx(float(area), rel=1e-12)


def test_idle_control_holds_the_speed_and_the_flows_balance(engine, load_step):
    result, t = load_step["rk4"], load_step["rk4"].time_s
    target = engine.params["idle"].idle_speed_rad_s
    before, end = np.searchsorted(t, 4.9), len(t) - 1
    for i in (before, end):
        assert result["crankshaft.speed_rad_s"][i] == pytest.approx(target, rel=2e-3)
        assert result["throttle.mass_flow_kg_s"][i] == pytest.approx(result["air.air_flow_kg_s"][i], rel=2e-3)
    assert result["combustion.torque_nm"][before] == pytest.approx(10.0, rel=1e-2)  # still settling a little
    assert result["combustion.torque_nm"][end] == pytest.approx(20.0, rel=1e-3)
    assert result["crankshaft.speed_rad_s"][t > 5.0].min() < 0.99 * target  # the step is felt
    assert result["idle.throttle_angle_rad"][end] > result["idle.throttle_angle_rad"][before]


def test_euler_at_1_ms_agrees_with_rk4(load_step):
    for name in ("crankshaft.speed_rad_s", "manifold.pressure_pa", "film.film_mass_kg"):
        rk4, euler = load_step["rk4"][name], load_step["euler"][name]
        assert np.max(np.abs(euler - rk4)) < 5e-3 * np.max(np.abs(rk4))
