"""Crossley & Cook's engine run from the published initial state to a steady state, checked
against a trim of the same equations."""

import numpy as np
import pytest
from scipy.optimize import fsolve

from enginelab.assemblies import crossley_cook_engine
from enginelab.core.simulation import Simulation
from enginelab.physics import crossley_cook as cc

LOAD_NM = 25.0  # the torque the published initial state delivers (24.95 N·m)


@pytest.fixture(scope="module")
def simulation():
    return Simulation(crossley_cook_engine(), step_s=1e-3, duration_s=30.0)


def _trim(angle_rad, load_nm):
    """Steady state of the same equations: ṁ_ai = ṁ_ao and T(m_a = ṁ_ao π/ω, ω) = T_load."""
    def residual(z):
        p, w = z[0] * 1e5, z[1] * 100.0
        m = float(cc.port_flow_kg_s(w, p))
        return [float(cc.throttle_flow_kg_s(angle_rad, p)) / m - 1.0,
                float(cc.torque_nm(m * np.pi / w, 14.6, np.radians(15.0), w)) - load_nm]
    z = fsolve(residual, [cc.INITIAL_MANIFOLD_PRESSURE_PA / 1e5, cc.INITIAL_SPEED_RAD_S / 100], xtol=1e-13)
    assert np.max(np.abs(residual(z))) < 1e-10
    return z[0] * 1e5, z[1] * 100.0


@pytest.mark.parametrize("angle_deg", [8.97, 10.0, 12.0])
def test_runs_from_the_published_initial_state_to_the_trimmed_steady_state(simulation, angle_deg):
    result = simulation.run(inputs={"throttle.angle_rad": np.radians(angle_deg), "crankshaft.load_torque_nm": LOAD_NM})
    assert result["manifold.pressure_pa"][0] == pytest.approx(0.543e5)
    assert result["crankshaft.speed_rad_s"][0] == pytest.approx(209.0)
    pressure, speed = _trim(np.radians(angle_deg), LOAD_NM)
    late = result.time_s > 20.0
    # the sampled charge makes the torque step once per intake event: compare the means
    assert result["manifold.pressure_pa"][late].mean() == pytest.approx(pressure, rel=2e-3)
    assert result["crankshaft.speed_rad_s"][late].mean() == pytest.approx(speed, rel=2e-3)
    assert np.ptp(result["crankshaft.speed_rad_s"][late]) < 0.01 * speed


def test_mass_balance_of_the_manifold_over_the_transient(simulation):
    """∫(ṁ_ai - ṁ_ao) dt equals the change of p_m divided by the filling constant 0.41328 bar/g."""
    result = simulation.run(inputs={"throttle.angle_rad": np.radians(12.0), "crankshaft.load_torque_nm": LOAD_NM})
    net = result["throttle.mass_flow_kg_s"] - result["ports.mass_flow_kg_s"]
    gained_kg = np.trapezoid(net, result.time_s)
    change_kg = (result["manifold.pressure_pa"][-1] - result["manifold.pressure_pa"][0]) / (cc.MANIFOLD_BAR_PER_G
                                                                                          * 1e5 / 1e-3)
    assert gained_kg == pytest.approx(change_kg, rel=1e-4)  # the trapezoid over 1 ms steps: 3e-5 here


def test_charge_is_sampled_once_per_intake_event_and_delayed_by_one(simulation):
    result = simulation.run(inputs={"throttle.angle_rad": np.radians(10.0), "crankshaft.load_torque_nm": LOAD_NM})
    events = np.flatnonzero(np.diff(result["induction.event_start_rad"]) > 0) + 1
    assert len(events) == int(result["induction.crank_angle_rad"][-1] // np.pi)
    sampled, delayed = result["induction.sampled_charge_kg"], result["induction.delayed_charge_kg"]
    assert np.array_equal(delayed[events], sampled[events - 1])  # the torque sees the previous event's charge
    # the integrator restarts with only the mass that came in after the event's end
    assert np.all(result["induction.intake_mass_kg"][events] < 0.1 * sampled[events])
    late = events[result.time_s[events] > 20.0]
    steady = result["ports.mass_flow_kg_s"][late] * np.pi / result["crankshaft.speed_rad_s"][late]
    np.testing.assert_allclose(sampled[late], steady, rtol=2e-3)


def test_parameters_from_dotted_keys_and_tables(simulation):
    engine = simulation.system
    params = engine.params_from_dict({"crankshaft.inertia_kg_m2": 0.28, "torque": {"air_fuel_ratio": 14.0}})
    result = simulation.run(params, inputs={"throttle.angle_rad": np.radians(10.0),
                                            "crankshaft.load_torque_nm": LOAD_NM})
    assert params["crankshaft"].inertia_kg_m2 == 0.28 and params["torque"].air_fuel_ratio == 14.0
    assert np.isfinite(result["crankshaft.speed_rad_s"]).all()
