"""Trim and exact linearisation: the trimmed point is an equilibrium of the nonlinear run, the linear
model predicts small steps to first order, and impossible targets or bad names are refused."""

import json

import numpy as np
import pytest
import scipy.io
import scipy.linalg

from enginelab import presets
from enginelab.analysis.operating_point import LinearModel, OperatingPoint, linearize, trim
from enginelab.core.simulation import Simulation
from enginelab.errors import ParameterError, SimulationError

SPEED, LOAD, PEDAL = "crankshaft.speed_rad_s", "crankshaft.load_torque_nm", "idle.pedal_angle_rad"
TARGET_RAD_S = 1500 * np.pi / 30


@pytest.fixture(scope="module")
def engine():
    return presets.load("cng-4hf1")


@pytest.fixture(scope="module")
def trimmed(engine):
    return trim(engine.system, engine.params, {SPEED: TARGET_RAD_S}, [LOAD], {PEDAL: 0.35})


def _run(engine, op, pedal_rad, duration_s):
    simulation = Simulation(engine.system, 1e-3, duration_s, output_step_s=duration_s)
    return simulation.run(engine.params, {**op.inputs, PEDAL: pedal_rad}, initial_state=op.states).final()


def test_the_trimmed_point_is_an_equilibrium_of_the_nonlinear_run(engine, trimmed):
    final = _run(engine, trimmed, trimmed.inputs[PEDAL], 2.0)
    assert final[SPEED] == pytest.approx(TARGET_RAD_S, rel=1e-7)
    assert final["manifold.pressure_pa"] == pytest.approx(trimmed.states["manifold.pressure_pa"], rel=1e-7)
    assert 0.0 < trimmed.inputs[LOAD] < 400.0  # a load a 4 L engine can carry at a part-open throttle


def test_the_linear_model_predicts_a_small_pedal_step_to_first_order(engine, trimmed):
    with pytest.warns(UserWarning, match="kink"):  # at λ = 1 (the next test)
        model = linearize(engine.system, engine.params, trimmed, [PEDAL, LOAD], [SPEED])
    assert model.B[model.state_names.index(SPEED), 1] == pytest.approx(-1.0 / engine.params["crankshaft"].inertia_kg_m2,
                                                                       rel=1e-12)  # dω/dt = (T - T_load)/J
    errors = []
    for step in (2e-3, 1e-3):
        n = len(model.state_names)  # x(t) of ẋ = A x + B u for a step u: the exponential of [[A, Bu], [0, 0]]
        augmented = np.zeros((n + 1, n + 1))
        augmented[:n, :n], augmented[:n, n] = model.A, model.B[:, 0] * step
        linear = (model.C @ scipy.linalg.expm(augmented * 0.3)[:n, n])[0]
        nonlinear = _run(engine, trimmed, trimmed.inputs[PEDAL] + step, 0.3)[SPEED] - TARGET_RAD_S
        errors.append(abs(nonlinear - linear) / abs(nonlinear))
        assert linear > 0.0 and errors[-1] < 0.02
    assert errors[1] == pytest.approx(errors[0] / 2, rel=0.2)  # the relative error halves with the step


def test_a_speed_the_engine_cannot_hold_under_its_load_is_reported_with_the_residuals(engine):
    with pytest.raises(SimulationError, match=r"no steady state meets them \(largest scaled residuals: "
                                              r"d\(crankshaft.speed_rad_s\)/dt"):
        trim(engine.system, engine.params, {SPEED: TARGET_RAD_S}, [PEDAL], {LOAD: 2000.0})


def test_bad_names_and_counts_are_refused_naming_the_field(engine):
    system, params = engine.system, engine.params
    with pytest.raises(ParameterError, match="targets = 'crankshaft.sped_rad_s': unknown targets; did you mean"):
        trim(system, params, {"crankshaft.sped_rad_s": 100.0}, [LOAD], {PEDAL: 0.3})
    with pytest.raises(ParameterError, match="fixed_inputs.idle.pedal_angle_rad = 'missing'"):
        trim(system, params, {SPEED: 100.0}, [LOAD], {})
    with pytest.raises(ParameterError, match=r"must be as many as the free inputs \(1"):
        trim(system, params, {SPEED: 100.0, "manifold.pressure_pa": 5e4}, [LOAD], {PEDAL: 0.3})


def test_the_lambda_corner_is_reported_as_a_kink_with_both_slopes(engine, trimmed):
    # the λ controller holds λ = 1 exactly, the corner of min(fuel, air / L_st): the torque follows
    # the fuel on one side of it and the air on the other
    with pytest.warns(UserWarning, match="on a kink in ecu.lambda_error_integral_s"):
        model = linearize(engine.system, engine.params, trimmed, [PEDAL, LOAD], [SPEED])
    below, above = model.kinks["ecu.lambda_error_integral_s"]
    row = model.state_names.index(SPEED)
    assert below[row] * above[row] < 0 and max(abs(below[row]), abs(above[row])) > 10 * min(abs(below[row]),
                                                                                           abs(above[row]))
    column = model.A[row, model.state_names.index("ecu.lambda_error_integral_s")]
    assert min(below[row], above[row]) < column < max(below[row], above[row])  # jacfwd's slope is neither side's
    assert SPEED not in model.kinks and "manifold.pressure_pa" not in model.kinks


def test_structure_modes_and_files(engine, trimmed, tmp_path):
    with pytest.warns(UserWarning):
        model = linearize(engine.system, engine.params, trimmed, [PEDAL, LOAD], [SPEED, "manifold.pressure_pa"])
    # the pedal and the load move the manifold pressure and the speed; the ECU meters the gas to
    # the air it estimates, so neither excites the λ states, and the idle integral is idle above idle
    structure = model.structure()
    assert structure["states"] == 6 and structure["controllability_rank"] == 2
    modes = model.modes()
    assert modes[0]["time_constant_s"] == np.inf  # the idle integral, at rest
    assert all(mode["real_per_s"] < 0 for mode in modes[1:])  # the rest is stable
    for suffix in (".npz", ".mat", ".json"):
        model.save(tmp_path / f"model{suffix}")
    np.testing.assert_array_equal(np.load(tmp_path / "model.npz")["A"], model.A)
    np.testing.assert_array_equal(scipy.io.loadmat(tmp_path / "model.mat")["B"], model.B)
    data = json.loads((tmp_path / "model.json").read_text())
    assert data["state_names"] == list(model.state_names) and np.allclose(data["C"], model.C, rtol=0, atol=0)
    with pytest.raises(ParameterError, match="must end in .npz, .mat or .json"):
        model.save(tmp_path / "model.txt")


def test_a_state_that_starts_at_zero_is_trimmed_from_the_presets_start():
    # si-2l's wall film starts at 0 kg; one Newton step on its own rate starts it near its steady
    # mass, and the trim then holds in the nonlinear run
    engine = presets.load("si-2l")
    fixed = {k: v for k, v in engine.operating_point.items() if k != LOAD}
    op = trim(engine.system, engine.params, {SPEED: 2500 * np.pi / 30}, [LOAD], fixed)
    assert 1e-5 < op.states["film.film_mass_kg"] < 1e-3
    simulation = Simulation(engine.system, 1e-3, 1.0, output_step_s=1.0)
    final = simulation.run(engine.params, op.inputs, initial_state={**op.states, **op.discrete}).final()
    assert final[SPEED] == pytest.approx(2500 * np.pi / 30, rel=1e-7)
    assert final["film.film_mass_kg"] == pytest.approx(op.states["film.film_mass_kg"], rel=1e-6)


def _model(a, b, c):
    names = [f"x{i}" for i in range(len(a))]
    point = OperatingPoint(dict.fromkeys(names, 0.0), {}, {"u": 0.0})  # zero sizes: unscaled
    return LinearModel(np.asarray(a, float), np.asarray(b, float), np.asarray(c, float), np.zeros((len(c), 1)),
                       tuple(names), ("u",), tuple(f"y{i}" for i in range(len(c))), point)


def test_finite_horizon_gramians_hold_an_integrator_and_converge_to_lyapunovs():
    """ẋ = u beside a mode at -2: W_c(T) = [[T, (1 - e^{-2T})/2], [·, (1 - e^{-4T})/4]]. A stable
    model's Gramians over a long horizon are the Lyapunov solutions (python-control's gram),
    also with a fast mode (doubling keeps e^{-At} from swamping them)."""
    import control

    horizon = 3.0
    controllability, _ = _model([[0.0, 0.0], [0.0, -2.0]], [[1.0], [1.0]], [[1.0, 0.0]]).gramians(horizon)
    np.testing.assert_allclose(controllability, [[horizon, (1 - np.exp(-2 * horizon)) / 2],
                                                 [(1 - np.exp(-2 * horizon)) / 2, (1 - np.exp(-4 * horizon)) / 4]],
                               rtol=1e-12)
    a, b, c = [[-1.0, 2.0], [0.0, -300.0]], [[0.5], [1.0]], [[1.0, 1.0]]
    stable = control.ss(a, b, c, 0)
    for ours, lyapunov in zip(_model(a, b, c).gramians(60.0), (control.gram(stable, "c"), control.gram(stable, "o"))):
        np.testing.assert_allclose(ours, lyapunov, rtol=1e-10, atol=1e-14)
    with pytest.raises(ParameterError, match="horizon_s"):
        _model(a, b, c).gramians(-1.0)


def test_a_guess_that_ends_off_a_steady_state_is_restarted():
    """si-2l at 1500 rpm with its pedal at 15°: from a load of 0 N·m least squares stalls where the
    λ correction is at its limit (no steady state); the restarts find the steady state that a good
    guess (the preset's 40 N·m) finds at once, λ = 1, and not the lean one the λ loop latches open."""
    engine = presets.load("si-2l")
    fixed = {k: v for k, v in engine.operating_point.items() if k != LOAD}
    found = [trim(engine.system, engine.params, {SPEED: TARGET_RAD_S}, [LOAD], fixed,
                  guess={LOAD: guess}) for guess in (40.0, 0.0)]
    assert found[1].inputs[LOAD] == pytest.approx(found[0].inputs[LOAD], rel=1e-9)
    assert found[1].states["lambda_sensor.measured_lambda_ratio"] == pytest.approx(1.0, abs=1e-9)
