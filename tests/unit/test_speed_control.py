"""Speed control of cng-4hf1 (Arifin et al.'s engine): the controller parts, PI and H-infinity
designs on its exact linearisation, and their closed loops on the nonlinear engine."""

import dataclasses
import warnings

import control
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.signal

from enginelab import presets
from enginelab.components.controllers import ThrottleActuator, ThrottleActuatorParams
from enginelab.control import speed_control
from enginelab.core.simulation import Simulation
from enginelab.errors import ParameterError
from enginelab.physics import control_loops

SPEED_RAD_S, LOAD_NM = 1500 * np.pi / 30, 150.0


@pytest.fixture(scope="module")
def engine():
    return presets.load("cng-4hf1")


@pytest.fixture(scope="module")
def plant(engine):
    return speed_control.speed_plant(engine, engine.params, SPEED_RAD_S, LOAD_NM)


@pytest.fixture(scope="module")
def hinf(plant):
    return speed_control.hinf_design(plant)


def test_the_zero_order_hold_matches_scipy():
    a, b = np.array([[-1.0, 2.0], [0.0, -30.0]]), np.array([[1.0, 0.0], [0.5, 1.0]])
    ad, bd = control_loops.zero_order_hold(jnp.asarray(a), jnp.asarray(b), 0.01)
    reference = scipy.signal.cont2discrete((a, b, np.eye(2), np.zeros((2, 2))), 0.01, method="zoh")
    np.testing.assert_allclose(ad, reference[0], atol=1e-15)
    np.testing.assert_allclose(bd, reference[1], atol=1e-15)


def test_the_throttle_keeps_its_travel_and_rate_and_reports_its_limitation():
    actuator = ThrottleActuator("throttle")
    simulation = Simulation(actuator_system(actuator), 1e-4, 0.5)
    result = simulation.run({"throttle": ThrottleActuatorParams()}, {"throttle.command_rad": 3.0})
    angle, limitation = result["throttle.angle_rad"], result["throttle.limitation_rad"]
    rate = np.diff(angle) / 1e-4
    assert rate.max() == pytest.approx(10.0, rel=1e-9)  # the rate limit
    assert angle[-1] == pytest.approx(np.pi / 2, abs=1e-9)  # the open end of the travel
    # the unlimited lag would be near the command by then: the limitation is the difference
    assert limitation[-1] == pytest.approx(np.pi / 2 - (3.0 - (3.0 - 0.35) * np.exp(-0.5 / 0.02)), rel=1e-6)
    inside = simulation.run({"throttle": ThrottleActuatorParams()}, {"throttle.command_rad": 0.36})
    assert np.max(np.abs(inside["throttle.limitation_rad"])) < 1e-12  # no limit acts: no limitation


def actuator_system(actuator):
    from enginelab.core.system import System

    return System([actuator], inputs=["throttle.command_rad"])


def test_the_plant_is_the_engines_minimal_throttle_to_speed_path(plant):
    # the speed mode and the manifold's filling, and the throttle's lag at -1/τ
    assert sorted(plant.throttle.poles().real) == pytest.approx([-50.0, -13.377, -2.0576], rel=1e-4)
    assert control.dcgain(plant.load) == pytest.approx(-0.9397, rel=1e-3)  # rad/s per N·m at constant pedal


def test_the_pi_loop_crosses_over_where_asked(plant):
    design = speed_control.pi_design(plant, crossover_rad_s=3.0)
    assert abs(design.loop(plant)(3j)) == pytest.approx(1.0, rel=1e-12)
    assert design.notes["integral_time_s"] == pytest.approx(2.0 / 3.0)
    with pytest.raises(ParameterError, match="crossover_rad_s"):
        speed_control.pi_design(plant, crossover_rad_s=-1.0)


def test_the_optimal_hinf_controllers_fast_pole_is_residualised_without_changing_its_loop(plant, hinf):
    assert hinf.notes["designed_fastest_pole_per_s"] < -1e7  # the optimal γ's near-singular Riccati solution
    assert hinf.notes["fastest_pole_per_s"] > -1000.0
    assert hinf.notes["order"] == hinf.notes["designed_order"] - 1
    assert hinf.notes["reduction_error_ratio"] < 1e-5
    closed = control.feedback(hinf.loop(plant), 1)
    assert np.all(closed.poles().real < 0)
    assert hinf.notes["phase_margin_deg"] > 60 and hinf.notes["gain_margin_ratio"] > 6


def test_a_suboptimal_gamma_gives_slow_poles_and_a_loop_close_to_the_optimal(plant, hinf):
    design = speed_control.hinf_design(plant, gamma_factor=1.1)
    assert design.notes["gamma_ratio"] == pytest.approx(1.1 * hinf.notes["optimal_gamma_ratio"])
    assert design.notes["designed_fastest_pole_per_s"] > -1000.0 and design.notes["order"] == 5
    assert design.notes["crossover_rad_s"] == pytest.approx(hinf.notes["crossover_rad_s"], rel=0.1)
    with pytest.raises(ParameterError, match="gamma_factor"):
        speed_control.hinf_design(plant, gamma_factor=0.9)


def test_the_antiwindup_gain_places_the_held_controllers_poles(hinf):
    k = hinf.controller
    held = np.linalg.eigvals(k.A - np.outer(hinf.antiwindup_gain_per_s, k.C[0]))
    expected = [p if p.real < -4.0 else -4.0 for p in k.poles()]
    np.testing.assert_allclose(np.sort_complex(held), np.sort_complex(expected), rtol=1e-6)


def test_a_small_set_speed_step_follows_the_linear_closed_loop(engine, plant, hinf):
    """The nonlinear engine in closed loop against the linear model's closed loop, for steps of
    2 and 1 rpm: within 0.5 % of the step throughout. (The error does not halve with the step, as
    it would on a smooth model: the engine sits on its λ corner, where the linear model is one
    side's and the nonlinear engine moves along both, 0.41 % of the step at 1 rpm, 0.46 % at 2.)"""
    errors = []
    for rpm in (2.0, 1.0):
        test = speed_control.SpeedTest(step_rad_s=rpm * np.pi / 30, load_step_nm=0.0, large_step_rad_s=0.0,
                                       duration_s=3.0, load_time_s=3.0, large_step_time_s=3.0,
                                       step_s=1e-3)  # the default 2 ms adds 0.4 % of a 1 rpm step
        result, _ = speed_control.speed_test(engine, engine.params, hinf, plant, test)
        time_s = result.time_s[result.time_s >= 1.0]
        linear = control.forced_response(control.feedback(hinf.loop(plant), 1), time_s - 1.0,
                                         np.full(time_s.size, test.step_rad_s)).outputs
        nonlinear = result[plant.speed][result.time_s >= 1.0] - SPEED_RAD_S
        errors.append(np.max(np.abs(nonlinear - linear)) / test.step_rad_s)
    assert max(errors) < 0.005


def test_antiwindup_keeps_the_command_at_the_throttles_limit_and_shortens_the_recovery(engine, plant):
    """A set speed the engine cannot reach for 2 s (the throttle at its open end), then one it can:
    with the anti-windup the command stays near the open end instead of winding up, and the speed
    settles at the new set point sooner."""
    design = speed_control.pi_design(plant)
    test = speed_control.SpeedTest(step_rad_s=3000 * np.pi / 30, step_time_s=0.5, load_step_nm=0.0,
                                   load_time_s=2.5, large_step_rad_s=-2700 * np.pi / 30, large_step_time_s=2.5,
                                   duration_s=6.0)
    runs = {}
    for name, gain in (("with", design.antiwindup_gain_per_s), ("without", np.zeros(1))):
        chosen = dataclasses.replace(design, antiwindup_gain_per_s=gain)
        result, metrics = speed_control.speed_test(engine, engine.params, chosen, plant, test)
        assert metrics["step_limited_frac"] > 0.5  # the throttle was at its limit
        runs[name] = np.max(result["speed_control.command_rad"]), metrics["large_step_settling_s"]
    assert runs["with"][0] < np.pi / 2 + 0.15 < np.pi / 2 + 0.3 < runs["without"][0]  # 1.70 and 1.89 rad
    assert runs["with"][1] < runs["without"][1] - 0.1  # 2.49 and 2.70 s


def test_the_sampled_controller_behaves_as_the_continuous_one(engine, plant, hinf):
    """Sampled every 2 ms, the H-infinity controller (poles to -290 rad/s) holds the load step's
    drop within 10 % of the continuous one's."""
    test = speed_control.SpeedTest(duration_s=7.0, large_step_time_s=7.0)
    _, continuous = speed_control.speed_test(engine, engine.params, hinf, plant, test)
    _, sampled = speed_control.speed_test(engine, engine.params, hinf, plant, test, sample_period_s=0.002)
    assert sampled["load_drop_rad_s"] == pytest.approx(continuous["load_drop_rad_s"], rel=0.1)
    assert np.isnan(sampled["stall_time_s"])


def test_the_robustness_batch_finds_the_engine_that_stalls(engine, plant, hinf):
    variations = {"air.peak_volumetric_eff": np.array([0.8, 1.0]), "crankshaft.inertia_kg_m2": np.array([0.8, 1.2])}
    test = speed_control.SpeedTest(load_step_nm=60.0, duration_s=7.0, large_step_time_s=7.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, metrics = speed_control.speed_test(engine, engine.params, hinf, plant, test, variations=variations)
    # 20 % less volumetric efficiency leaves too little torque at full throttle for 210 N·m
    assert metrics["stall_time_s"][0] > test.load_time_s and np.isnan(metrics["stall_time_s"][1])
    with pytest.raises(ParameterError, match="air.peak_volumetric"):
        speed_control.speed_test(engine, engine.params, hinf, plant, test, variations={"air.peak_volumetric": [1.0]})


def test_a_high_order_controller_gets_its_antiwindup_and_an_engine_with_more_inputs_runs():
    """si-2l's H-infinity controller has order 9 and poles to -350 1/s: its anti-windup poles are
    placed all the same (in scaled time), and its speed test holds the engine's other inputs
    (battery voltage, coolant temperature) at the operating point's values."""
    engine = presets.load("si-2l")
    plant = speed_control.speed_plant(engine, engine.params, SPEED_RAD_S, 40.0)
    design = speed_control.hinf_design(plant)
    k = design.controller
    held = np.linalg.eigvals(k.A - np.outer(design.antiwindup_gain_per_s, k.C[0]))
    expected = [p if p.real < -4.0 else -4.0 for p in k.poles()]
    assert k.nstates > 6
    # two poles go to -4 1/s: a double root, whose computed pair splits by the square root of the
    # round-off, so the characteristic polynomials are compared
    np.testing.assert_allclose(np.real(np.poly(held)), np.real(np.poly(expected)), rtol=1e-5)
    test = speed_control.SpeedTest(step_time_s=0.2, duration_s=0.6, load_time_s=0.6, large_step_time_s=0.6)
    _, metrics = speed_control.speed_test(engine, engine.params, design, plant, test)
    assert np.isnan(metrics["stall_time_s"]) and metrics["step_overshoot_frac"] < 0.1


@pytest.mark.filterwarnings("ignore:stability_margins:UserWarning")  # python-control reads them off a grid
def test_a_pi_designed_for_a_10_ms_ecu_crosses_where_asked_and_the_hinf_loses_its_margins(plant, hinf):
    """The sampled loop (zero-order holds of controller and plant) of a PI designed at 10 ms crosses
    at the asked 4 rad/s; the continuous design sampled so crosses lower. The H-infinity design,
    sampled at 10 ms, keeps a gain margin of about 3 where it had 38: its feed-through reaches past
    the hold's Nyquist frequency."""
    period = 0.01
    discrete = speed_control.pi_design(plant, 4.0, sample_period_s=period)
    _, _, _, crossover = control.margin(discrete.loop(plant, period))
    assert crossover == pytest.approx(4.0, rel=1e-6) and discrete.notes["sample_period_s"] == period
    _, _, _, continuous_crossover = control.margin(speed_control.pi_design(plant, 4.0).loop(plant, period))
    assert continuous_crossover < 3.99
    sampled = speed_control.hinf_design(plant, sample_period_s=period).notes
    assert sampled["gain_margin_ratio"] < 5 < 30 < hinf.notes["gain_margin_ratio"]
    with pytest.raises(ParameterError, match="crossover_rad_s"):
        speed_control.pi_design(plant, 200.0, sample_period_s=period)
