"""Mean-value turbo-diesel (turbo-diesel-bf6m1015): rated point, turbo balances, and Luo et al.'s
qualitative effects of rotor inertia and intake temperature."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.core.simulation import Simulation

RATED = 2100 * np.pi / 30
PART = 1500 * np.pi / 30


@pytest.fixture(scope="module")
def engine():
    return presets.load("turbo-diesel-bf6m1015")


def _bench_run(engine, speed, pedal, duration_s, **changes):
    bench = presets.on_dynamometer(engine, speed)
    params = bench.system.params_from_dict(changes, base=bench.params)
    simulation = Simulation(bench.system, 1e-3, duration_s)
    pedal = pedal(simulation.time_s) if callable(pedal) else pedal
    return simulation.run(params, {"fueling.pedal_frac": pedal, "dynamometer.set_speed_rad_s": speed})


@pytest.fixture(scope="module")
def rated(engine):
    return _bench_run(engine, RATED, 1.0, 15.0)


def test_rated_point_is_about_300_kw_at_2100_rpm_with_2_bar_boost(engine, rated):
    """Luo et al. Table 1: 300 kW at 2100 rpm; the illustrative turbocharger gives about 2 bar boost."""
    final = rated.final()
    assert final["combustion.torque_nm"] * RATED == pytest.approx(300e3, rel=0.1)
    assert 1.8e5 < final["intake.pressure_pa"] < 2.6e5 and final["combustion.lambda_ratio"] > 1.3
    assert engine.metadata["illustrative"] is True
    assert engine.params["air"].displacement_m3 == pytest.approx(6 * np.pi / 4 * 0.132 ** 2 * 0.145, rel=2e-3)


def test_turbo_and_manifolds_balance_at_steady_state(engine, rated):
    final = rated.final()
    cooler = engine.params["intercooler"]
    compressed = final["compressor.outlet_temperature_k"]
    # the cooler's effectiveness by its definition, (ϑ_in - ϑ_out)/(ϑ_in - ϑ_coolant), at the intake's
    # settled temperature (its energy balance through a transient: the test after this one)
    effectiveness = (compressed - final["intake.temperature_k"]) / (compressed - cooler.coolant_temperature_k)
    assert effectiveness == pytest.approx(cooler.effectiveness_eff, rel=1e-3)
    assert final["turbine.power_w"] == pytest.approx(final["compressor.power_w"], rel=1e-3)  # shaft steady
    assert final["compressor.mass_flow_kg_s"] == pytest.approx(final["air.air_flow_kg_s"], rel=1e-4)
    exhaust_in = final["air.air_flow_kg_s"] + final["fueling.fuel_flow_kg_s"]
    assert final["turbine.mass_flow_kg_s"] == pytest.approx(exhaust_in, rel=1e-3)


@pytest.fixture(scope="module")
def pedal_step(engine):
    """A pedal step from 0.3 to 1 at 0.5 s, at 1800 rpm, 3 s."""
    return _bench_run(engine, 1800 * np.pi / 30, lambda t: np.interp(t, [0.5, 0.6], [0.3, 1.0]), 3.0)


def test_the_adiabatic_intake_conserves_mass_and_energy_through_a_transient(engine, pedal_step):
    """The charge-air manifold, adiabatic, through the pedal step: its mass pV/(Rϑ) changes by the
    integral of the compressor's flow in minus the cylinders' flow out, and its internal energy
    U = pV/(κ-1) by the enthalpy c_p ϑ carried in (at the intercooler's outlet temperature) minus
    that carried out (at its own): Δ(pV) = κR ∫(ṁ_in ϑ_in - ṁ_out ϑ) dt (Kiencke & Nielsen eq.
    3.42-3.46), by the trapezoidal rule at 1 ms. A steady state cannot show this: any manifold
    whose temperature relaxes towards its inflow's settles at the inflow's temperature."""
    result, intake = pedal_step, engine.params["intake"]
    pressure, temperature = result["intake.pressure_pa"], result["intake.temperature_k"]
    inflow, outflow = result["compressor.mass_flow_kg_s"], result["air.air_flow_kg_s"]
    assert inflow.min() > 0.0  # no back flow through the compressor: the inflow's temperature is the cooler's
    assert pressure[-1] > 1.1 * pressure[0] and np.ptp(temperature) > 5.0  # a real transient
    mass = pressure * intake.volume_m3 / (intake.gas_constant_j_kgk * temperature)
    assert mass[-1] - mass[0] == pytest.approx(np.trapezoid(inflow - outflow, result.time_s), rel=1e-3)
    enthalpy_flow = inflow * result["intercooler.outlet_temperature_k"] - outflow * temperature
    gained = intake.heat_capacity_ratio * intake.gas_constant_j_kgk * np.trapezoid(enthalpy_flow, result.time_s)
    assert (pressure[-1] - pressure[0]) * intake.volume_m3 == pytest.approx(gained, rel=1e-3)


def test_exhaust_manifold_mass_integral_matches_in_minus_out(engine, pedal_step):
    """A pedal step at 1800 rpm, the exhaust temperature rising with it: the exhaust manifold's mass
    pV/(Rϑ) changes by the integral of air + fuel in minus the turbine's flow out."""
    result = pedal_step
    exhaust = engine.params["exhaust"]
    mass = result["exhaust.pressure_pa"] * exhaust.volume_m3 / (exhaust.gas_constant_j_kgk *
                                                               result["exhaust.temperature_k"])
    net = result["air.air_flow_kg_s"] + result["fueling.fuel_flow_kg_s"] - result["turbine.mass_flow_kg_s"]
    gained = np.trapezoid(net, result.time_s)
    assert abs(result["exhaust.temperature_k"][-1] - result["exhaust.temperature_k"][0]) > 100.0  # a real transient
    assert mass[-1] - mass[0] == pytest.approx(gained, rel=1e-3)


def test_lower_rotor_inertia_gives_faster_boost_after_a_load_step(engine):
    """Luo et al.: the rotor inertia 0.0005 instead of 0.00085 kg·m² speeds up the boost rise."""
    def time_to(result, boost_pa):
        t, p = result.time_s, result["intake.pressure_pa"]
        return t[np.argmax((t > 1.0) & (p >= boost_pa))] - 1.0

    def pedal(t):
        return np.where(t >= 1.0, 1.0, 0.2)
    original = _bench_run(engine, PART, pedal, 8.0, **{"turbo.inertia_kg_m2": 0.00085})
    lighter = _bench_run(engine, PART, pedal, 8.0, **{"turbo.inertia_kg_m2": 0.0005})
    assert time_to(lighter, 1.25e5) < 0.8 * time_to(original, 1.25e5)
    assert lighter["intake.pressure_pa"][3000] > original["intake.pressure_pa"][3000]
    assert lighter["combustion.torque_nm"][3000] > original["combustion.torque_nm"][3000]  # smoke limit lifts sooner


def test_hotter_intake_air_lowers_air_flow_and_lambda(engine):
    """Luo et al.: intake air at 370 K instead of 330 K lowers the air flow and λ (an ideal
    intercooler, ε = 1, sets the charge-air temperature to its coolant's)."""
    def charge_air_at(temperature_k):
        return _bench_run(engine, PART, 0.7, 6.0, **{"intercooler.effectiveness_eff": 1.0,
                                                     "intercooler.coolant_temperature_k": temperature_k}).final()
    cool, hot = charge_air_at(330.0), charge_air_at(370.0)
    assert cool["intake.temperature_k"] == pytest.approx(330.0, rel=1e-3)
    assert hot["intake.temperature_k"] == pytest.approx(370.0, rel=1e-3)
    assert hot["air.air_flow_kg_s"] < 0.92 * cool["air.air_flow_kg_s"]
    assert hot["combustion.lambda_ratio"] < cool["combustion.lambda_ratio"]


def test_governor_holds_the_speed_below_high_idle(engine):
    simulation = Simulation(engine.system, 1e-3, 10.0)
    result = simulation.run(engine.params, {"fueling.pedal_frac": 1.0, "crankshaft.load_torque_nm": 300.0})
    assert result["crankshaft.speed_rad_s"].max() < engine.params["fueling"].high_idle_speed_rad_s
