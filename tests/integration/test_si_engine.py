"""The mean-value SI engine (si-2l preset): mass balance, tip-in time constant, reverse flow."""

import numpy as np
import pytest

from enginelab import assemblies, presets
from enginelab.core.simulation import Simulation
from enginelab.errors import ParameterError, WiringError
from enginelab.physics import manifold

SPEED = 2000 * np.pi / 30


@pytest.fixture(scope="module")
def bench():
    """The si-2l engine held at 2000 rpm on a dynamometer."""
    engine = presets.on_dynamometer(presets.load("si-2l"), SPEED)
    return Simulation(engine.system, step_s=1e-4, duration_s=0.6), engine.params


def _bench_inputs(angle, speed=SPEED):
    return {"idle.pedal_angle_rad": angle, "dynamometer.set_speed_rad_s": speed, "injectors.battery_voltage_v": 14.0,
            "ecu.coolant_temperature_k": 363.0}


def test_preset_states_that_it_is_illustrative():
    engine = presets.load("si-2l")
    assert engine.metadata["illustrative"] is True and "licence" in engine.metadata
    assert engine.params["throttle"].closed_angle_rad == pytest.approx(np.radians(7.0))
    with pytest.raises(ParameterError, match="did you mean 'si-2l'"):
        presets.load("si2l")


def test_steady_state_throttle_flow_equals_cylinder_flow():
    engine = presets.load("si-2l")
    result = Simulation(engine.system, 1e-3, 24.0).run(engine.params, inputs=engine.operating_point)
    final = result.final()
    assert final["throttle.mass_flow_kg_s"] == pytest.approx(final["air.air_flow_kg_s"], rel=1e-9)
    assert final["combustion.torque_nm"] == pytest.approx(40.0, rel=1e-9)
    assert final["film.cylinder_fuel_flow_kg_s"] == pytest.approx(final["injectors.injected_flow_kg_s"], rel=1e-9)


def test_manifold_mass_integral_matches_in_minus_out(bench):
    simulation, params = bench
    angle = np.radians(np.interp(simulation.time_s, [0.05, 0.15], [10.0, 25.0]))  # a smooth tip-in
    result = simulation.run(params, inputs=_bench_inputs(angle))
    net = result["throttle.mass_flow_kg_s"] - result["air.air_flow_kg_s"]
    gained = np.trapezoid(net, result.time_s)
    assert result["manifold.mass_kg"][-1] - result["manifold.mass_kg"][0] == pytest.approx(gained, rel=1e-4)


def test_tip_in_time_constant_is_v_m_over_eta_v_v_d_n_over_120(bench):
    """With the throttle choked (p_m < 0.528 p0) the inflow is fixed, so after a tip-in the
    manifold pressure rises as 1 - exp(-t/τ) with τ = V_m/(η_v V_d N/120) = 4π V_m/(η_v V_d ω)."""
    simulation, params = bench
    angle = np.where(simulation.time_s >= 0.1, np.radians(13.0), np.radians(9.0))
    result = simulation.run(params, inputs=_bench_inputs(angle))
    p, t = result["manifold.pressure_pa"], result.time_s
    assert p.max() < 0.52e5  # still choked
    eta_v = result["air.volumetric_eff"][-1]
    air = params["air"]
    tau = float(manifold.filling_time_constant_s(params["manifold"].volume_m3, eta_v, air.displacement_m3, SPEED))
    before, after = p[np.searchsorted(t, 0.1)], p[-1]
    reached = np.interp(before + (1 - np.exp(-1)) * (after - before), p[t >= 0.1], t[t >= 0.1]) - 0.1
    assert reached == pytest.approx(tau, rel=0.01)
    assert tau == pytest.approx(params["manifold"].volume_m3 / (eta_v * air.displacement_m3 * 2000 / 120))


def test_reverse_flow_when_the_manifold_is_above_ambient(bench):
    simulation, params = bench
    high = {**params, "manifold": params["manifold"].replace(initial_pressure_pa=1.3e5)}
    result = simulation.run(high, inputs=_bench_inputs(np.radians(60.0), speed=50.0))
    flow = result["throttle.mass_flow_kg_s"]
    assert flow[0] < 0.0 and flow[-1] > 0.0  # out through the throttle, then in again
    assert np.all(np.isfinite(flow)) and result["manifold.pressure_pa"][-1] < 1.0e5


def test_dynamometer_variant_replaces_crankshaft_and_load():
    bench = presets.on_dynamometer(presets.load("si-2l"), SPEED)
    assert "crankshaft" not in bench.system.components and "crankshaft.load_torque_nm" not in bench.operating_point
    assert bench.operating_point["dynamometer.set_speed_rad_s"] == SPEED
    with pytest.raises(WiringError, match="has no crankshaft"):
        assemblies.on_dynamometer(bench.system)


def test_an_engine_held_at_its_own_steady_speed_makes_the_torque_of_its_free_steady_state():
    """The generic test-bench rewrite on Crossley & Cook's engine: at the speed where the free
    engine carries its 25 N·m, the dynamometer sees the same 25 N·m."""
    engine = presets.load("crossley-cook")
    free = Simulation(engine.system, 1e-3, 8.0).run(engine.params, engine.operating_point).final()
    bench = presets.on_dynamometer(engine, free["crankshaft.speed_rad_s"])
    held = Simulation(bench.system, 1e-3, 8.0).run(bench.params, bench.operating_point).final()
    assert held[bench.signals["torque"]] == pytest.approx(25.0, rel=1e-6)
    assert held["manifold.pressure_pa"] == pytest.approx(free["manifold.pressure_pa"], rel=1e-6)
