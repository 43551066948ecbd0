"""EGR (si-2l-egr on the dynamometer at 2000 rpm): the adiabatic manifold mixes throttle air and
cooled exhaust, the EGR fraction obeys its species balance, and the cylinders burn the fresh-air
share — so at the same speed and throttle, EGR raises the manifold pressure and cuts the pumping
loss per unit of fuel."""

import numpy as np
import pytest
from scipy.integrate import trapezoid

from enginelab import presets
from enginelab.core.simulation import Simulation

SPEED = 2000 * np.pi / 30


@pytest.fixture(scope="module")
def bench():
    return presets.on_dynamometer(presets.load("si-2l-egr"), SPEED)


def _run(bench, command, duration_s=6.0):
    simulation = Simulation(bench.system, 1e-3, duration_s)
    return simulation.run(bench.params, {**bench.operating_point, "egr.command_frac": command})


@pytest.fixture(scope="module")
def runs(bench):
    return {command: _run(bench, command) for command in (0.0, 0.3)}


def test_steady_egr_fraction_and_temperature_are_the_mixing_closed_forms(bench, runs):
    final = runs[0.3].final()
    air, egr = final["throttle.mass_flow_kg_s"], final["egr.mass_flow_kg_s"]
    assert final["manifold.egr_frac"] == pytest.approx(egr / (air + egr), rel=1e-4)
    mixed = (air * bench.params["manifold"].inflow_temperature_k + egr * bench.params["egr"].egr_temperature_k)
    assert final["manifold.temperature_k"] == pytest.approx(mixed / (air + egr), rel=1e-4)  # enthalpy balance
    assert final["dilution.fresh_air_flow_kg_s"] == pytest.approx(air, rel=1e-4)  # the fresh air is what came in


def test_the_ecu_meters_for_the_fresh_air_it_estimates_and_its_loop_takes_out_the_error(bench, runs):
    """The ECU knows its valve command, not the EGR flow: its model of the valve (7 % under the
    valve's area) puts the EGR flow at 0.93 of the engine's, so it overrates the fresh air and, open
    loop, λ falls below 1 by about that error (with its map's). The λ loop's integral leaves no
    steady error: its slowest mode decays with T_i (1 + k_p)/k_p ≈ 1.3 s, so that 6 s after the
    start λ is within 1e-3 of 1."""
    final = runs[0.3].final()
    assert final["ecu_egr.egr_flow_kg_s"] == pytest.approx(1.4 / 1.5 * final["egr.mass_flow_kg_s"], rel=1e-9)
    assert final["ecu_egr.fresh_air_flow_kg_s"] > 1.01 * final["dilution.fresh_air_flow_kg_s"]
    open_loop = {**bench.params, "ecu": bench.params["ecu"].replace(proportional_gain_ratio=0.0)}
    free = Simulation(bench.system, 1e-3, 6.0).run(open_loop, {**bench.operating_point,
                                                                 "egr.command_frac": 0.3}).final()
    assert free["combustion.lambda_ratio"] == pytest.approx(
        free["dilution.fresh_air_flow_kg_s"] / free["ecu_egr.fresh_air_flow_kg_s"], rel=2e-3)
    assert free["combustion.lambda_ratio"] < 0.99
    assert final["combustion.lambda_ratio"] == pytest.approx(1.0, abs=1e-3)


def test_egr_mass_in_the_manifold_is_the_integral_of_in_minus_out(runs):
    result = runs[0.3]
    t = result.time_s
    stored = result["manifold.egr_frac"] * result["manifold.mass_kg"]
    net = result["egr.mass_flow_kg_s"] - result["dilution.egr_flow_kg_s"]
    assert stored[-1] - stored[0] == pytest.approx(trapezoid(net, t), rel=1e-3)
    assert stored[-1] > 0.0


def test_egr_raises_manifold_pressure_and_cuts_fuel_per_unit_of_work(runs):
    without, with_egr = runs[0.0].final(), runs[0.3].final()
    assert with_egr["manifold.pressure_pa"] > 1.3 * without["manifold.pressure_pa"]
    assert with_egr["manifold.temperature_k"] > without["manifold.temperature_k"] + 20.0
    assert without["manifold.egr_frac"] == 0.0

    def fuel_per_work(final):
        return final["film.cylinder_fuel_flow_kg_s"] / (final["combustion.torque_nm"] * SPEED)
    assert fuel_per_work(with_egr) < 0.98 * fuel_per_work(without)
