"""Fuel path of the si-2l engine on a dynamometer: the ECU's own air estimate, wall film and its
compensation, closed-loop λ, battery-voltage dead-time correction."""

import numpy as np
import pytest

from enginelab import assemblies, presets
from enginelab.core.simulation import Simulation
from enginelab.physics import cylinder_charge

SPEED = 2000 * np.pi / 30


def _inputs(pedal_rad, voltage_v=14.0, coolant_k=363.0):
    return {"idle.pedal_angle_rad": pedal_rad, "dynamometer.set_speed_rad_s": SPEED,
            "injectors.battery_voltage_v": voltage_v, "ecu.coolant_temperature_k": coolant_k}


@pytest.fixture(scope="module")
def bench():
    """The si-2l engine held at 2000 rpm on a dynamometer."""
    engine = presets.on_dynamometer(presets.load("si-2l"), SPEED)
    return Simulation(engine.system, step_s=5e-4, duration_s=3.0), engine.params


def _exact_ecu(params):
    """The ECU as if it knew the engine: its map holds the engine's η_v at the bench speed (a node
    of the map) and its film model is the engine's."""
    air, estimate, film = params["air"], params["air_estimate"], params["film"]
    eta_v = float(cylinder_charge.volumetric_efficiency(SPEED, air.peak_volumetric_eff, air.peak_volumetric_speed_rad_s,
                                                        air.volumetric_droop_ratio))
    assert np.isclose(np.asarray(estimate.map_speed_rad_s), SPEED, rtol=1e-12).any()
    table = tuple(tuple(eta_v for _ in row) for row in estimate.map_volumetric_eff)
    return {**params, "air_estimate": estimate.replace(map_volumetric_eff=table),
            "ecu": params["ecu"].replace(film_deposit_frac=film.deposit_frac,
                                         film_evaporation_time_s=film.evaporation_time_s)}


def _run(bench, tip_in=True, voltage=14.0, exact=True, **ecu_changes):
    simulation, params = bench
    angle = np.where(simulation.time_s >= 1.0, np.radians(20.0 if tip_in else 10.0), np.radians(10.0))
    params = _exact_ecu(params) if exact else params
    params = {**params, "ecu": params["ecu"].replace(**ecu_changes)}
    return simulation.run(params, inputs=_inputs(angle, voltage), initial_state=_warm_start(simulation, params))


def _warm_start(simulation, params):
    """The states of steady running at the initial pedal (film, λ loop, sensor, manifold), so that
    only the tip-in disturbs λ."""
    first = simulation.run(params, inputs=_inputs(np.radians(10.0))).final()
    return {name: first[name] for name in simulation.system.states}


def test_steady_film_holds_x_tau_times_the_flow(bench):
    simulation, params = bench
    result = simulation.run(params, inputs=_inputs(np.radians(10.0)))
    film = params["film"]
    assert result["film.film_mass_kg"][-1] == pytest.approx(
        film.deposit_frac * film.evaporation_time_s * result["injectors.injected_flow_kg_s"][-1], rel=1e-3)


def test_tip_in_lambda_excursion_without_and_with_film_compensation(bench):
    """Open loop (k_p = 0) with an ECU that knows the engine: without compensation the wall film
    soaks up fuel and the mixture goes lean after the tip-in; with a perfect film model the
    excursion vanishes; with a 30 % wrong estimate of X it is still far smaller."""
    window = slice(None)
    off = _run(bench, proportional_gain_ratio=0.0, film_compensation_frac=0.0)["combustion.lambda_ratio"][window]
    on = _run(bench, proportional_gain_ratio=0.0, film_compensation_frac=1.0)["combustion.lambda_ratio"][window]
    rough = _run(bench, proportional_gain_ratio=0.0, film_compensation_frac=1.0,
                 film_deposit_frac=0.21)["combustion.lambda_ratio"][window]
    assert np.max(off) > 1.05  # lean spike of several percent
    assert np.max(np.abs(on - 1.0)) < 1e-3
    assert np.max(np.abs(rough - 1.0)) < 0.5 * np.max(np.abs(off - 1.0))


def test_shipped_ecu_measures_so_a_tip_in_moves_lambda(bench):
    """As shipped, the ECU estimates the air from the manifold pressure with its own map and
    models the film within 10 %: the tip-in goes more than 10 % lean without film compensation;
    with it the excursion is at least 5 times smaller, but not zero (the ECU is not told the
    engine's air flow or film)."""
    off = _run(bench, exact=False, film_compensation_frac=0.0)["combustion.lambda_ratio"]
    on = _run(bench, exact=False, film_compensation_frac=1.0)["combustion.lambda_ratio"]
    assert np.max(off) > 1.10
    assert 2e-3 < np.max(np.abs(on - 1.0)) < 0.2 * np.max(np.abs(off - 1.0))


def test_open_loop_lambda_is_the_ratio_of_the_engines_and_the_ecus_volumetric_efficiency(bench):
    """Open loop, the ECU meters fuel for the air its map predicts, so the steady λ is η_v/η̂_v;
    closed loop the PI correction takes out the map's error."""
    open_loop = _run(bench, tip_in=False, exact=False, proportional_gain_ratio=0.0)
    ratio = open_loop["air.volumetric_eff"][-1] / open_loop["air_estimate.volumetric_eff"][-1]
    assert abs(ratio - 1.0) > 5e-3  # the map differs from the engine
    assert open_loop["combustion.lambda_ratio"][-1] == pytest.approx(ratio, rel=1e-4)
    simulation, params = bench
    closed = Simulation(simulation.system, step_s=1e-3, duration_s=6.0).run(params, _inputs(np.radians(10.0)))
    assert closed["combustion.lambda_ratio"][-1] == pytest.approx(1.0, abs=2e-3)


def test_closed_loop_lambda_converges_to_one_despite_an_injector_error(bench):
    """The injectors flow 5 % more than the ECU believes: open loop λ = 1/1.05; the PI loop brings it to 1."""
    params = _exact_ecu(bench[1])
    simulation = Simulation(assemblies.on_dynamometer(assemblies.si_engine()), step_s=1e-3, duration_s=6.0)
    bigger = {**params, "injectors": params["injectors"].replace(effective_area_m2=1.05 * 1.4e-7)}
    inputs = _inputs(np.radians(10.0))
    open_loop = simulation.run({**bigger, "ecu": bigger["ecu"].replace(proportional_gain_ratio=0.0)}, inputs)
    closed = simulation.run(bigger, inputs)
    assert open_loop["combustion.lambda_ratio"][-1] == pytest.approx(1 / 1.05, rel=2e-3)
    assert closed["combustion.lambda_ratio"][-1] == pytest.approx(1.0, abs=2e-3)
    assert closed["ecu.correction_ratio"][-1] == pytest.approx(1 / 1.05, rel=3e-3)


def test_battery_voltage_dead_time_is_compensated(bench):
    """At 11 V the injector opens later (Δt × 14/11); the ECU adds the same Δt (eq. 3.36), so λ holds."""
    low = _run(bench, tip_in=False, voltage=11.0)
    nominal = _run(bench, tip_in=False, voltage=14.0)
    assert low["ecu.injection_time_s"][-1] - nominal["ecu.injection_time_s"][-1] == pytest.approx(1e-3 * (14 / 11 - 1),
                                                                                                  rel=1e-6)
    assert low["combustion.lambda_ratio"][-1] == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("coolant_k, enrichment", [(363.0, 0.0), (293.0, 0.18), (233.0, 0.3)])
def test_warm_up_enrichment_runs_the_cold_engine_rich(bench, coolant_k, enrichment):
    """30 % extra fuel at -20 °C falling to none at 80 °C: at 20 °C, 18 % and λ = 1/1.18 = 0.847
    (open loop, so that λ shows the enrichment alone)."""
    simulation, params = bench
    params = _exact_ecu(params)
    open_loop = {**params, "ecu": params["ecu"].replace(proportional_gain_ratio=0.0)}
    result = simulation.run(open_loop, _inputs(np.radians(10.0), coolant_k=coolant_k))
    assert result["ecu.enrichment_frac"][-1] == pytest.approx(enrichment)
    assert result["combustion.lambda_ratio"][-1] == pytest.approx(1.0 / (1.0 + enrichment), rel=2e-3)
