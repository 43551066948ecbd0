"""The four-state idle engine (idle-4) with the Guzzella & Onder-style parameter set: its air path
reproduces the set's formulas, the idle controller holds the speed, and Euler's method at 1 ms
agrees with RK4 because every time constant is far longer than the step."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.simulation import Simulation


@pytest.fixture(scope="module")
def engine():
    return presets.preset("idle-4")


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
    assert len(engine.system.states) == 4


def test_the_air_path_is_the_parameter_sets_formulas(engine, load_step):
    result = load_step["rk4"]
    i = np.searchsorted(result.time_s, 4.9)
    speed, pressure = result["crankshaft.speed_rad_s"][i], result["manifold.pressure_pa"][i]
    residual = 1.1 - 0.1 * (1.0e5 / pressure) ** (1 / 1.35)  # (V_c + V_d)/V_d - V_c/V_d (p_e/p_m)^(1/κ)
    assert result["air.volumetric_eff"][i] == pytest.approx((0.6 + 0.002 * speed) * residual, rel=1e-12)
    degrees = np.degrees(result["idle.throttle_angle_rad"][i])
    assert result["throttle.area_m2"][i] == pytest.approx(3e-6 + 6e-6 * degrees, rel=1e-4)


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
