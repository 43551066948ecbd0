"""The λ loop with its transport delay: Padé approximants converge to the exact delay's margins,
the phase margin falls by ω_c T, the loop goes unstable at the delay margin, and the loop is that
of the engine (its poles are those of the exact linearisation's λ states)."""

import warnings

import control
import numpy as np
import pytest

from enginelab import presets
from enginelab.analysis.operating_point import linearize, trim
from enginelab.components.fuel import LambdaSensorParams
from enginelab.control.lambda_control import LambdaLoop, margins_against_delay
from enginelab.errors import ParameterError

LAMBDA_STATES = ("ecu.lambda_error_integral_s", "lambda_sensor.transport_lambda_ratio",
                 "lambda_sensor.measured_lambda_ratio")


def test_pade_approximants_converge_to_the_exact_delays_margins():
    margins = margins_against_delay(LambdaLoop(), [0.05, 0.2, 0.5])
    errors = [np.max(np.abs(margins[f"pade {order}"]["gain_margin_ratio"] / margins["exact"]["gain_margin_ratio"]
                            - 1)) for order in (1, 2, 3, 5)]
    assert errors == sorted(errors, reverse=True)  # each order closer than the one before
    assert errors[0] > 0.25 and errors[-1] < 1e-6  # first order: a gain margin 30 % too large
    np.testing.assert_allclose(margins["pade 5"]["phase_margin_deg"], margins["exact"]["phase_margin_deg"],
                               rtol=1e-9)


def test_the_exact_phase_margin_falls_by_the_crossover_times_the_delay():
    """A delay leaves |L| and so ω_c as they are and subtracts ω_c T from the phase margin."""
    loop = LambdaLoop()
    delays = np.array([0.01, 0.1, 0.4])
    margins = margins_against_delay(loop, delays, ())["exact"]
    np.testing.assert_allclose(margins["crossover_rad_s"], loop.crossover_rad_s(), rtol=1e-12)
    np.testing.assert_allclose(margins["phase_margin_deg"],
                               loop.margins(0.0)["phase_margin_deg"] - np.degrees(loop.crossover_rad_s() * delays),
                               rtol=1e-10)
    assert loop.margins(0.0)["gain_margin_ratio"] == np.inf  # a PI and a lag never reach -180°


def test_at_the_delay_margin_the_closed_loop_has_poles_on_the_imaginary_axis():
    loop = LambdaLoop(sensor=LambdaSensorParams(sensor_time_s=0.05))
    limit = loop.delay_margin_s()
    poles = [control.feedback(loop.open_loop(delay, 8), 1).poles() for delay in (0.95 * limit, limit, 1.05 * limit)]
    assert max(poles[0].real) < 0 < max(poles[2].real)
    critical = poles[1][np.argmax(poles[1].real)]
    assert abs(critical.real) < 1e-6 * abs(critical) and abs(critical.imag) == pytest.approx(loop.crossover_rad_s(),
                                                                                            rel=1e-6)


def test_the_loop_is_the_engines_own():
    """cng-4hf1 at 1500 rpm and 150 N·m: the λ states of the exact linearisation have the closed-
    loop poles of the loop with the first-order Padé delay the sensor uses, to round-off."""
    engine = presets.load("cng-4hf1")
    pedal = "idle.pedal_angle_rad"
    point = trim(engine.system, engine.params, {"crankshaft.speed_rad_s": 50 * np.pi}, [pedal],
                 {"crankshaft.load_torque_nm": 150.0}, guess={pedal: engine.operating_point[pedal]})
    loop = LambdaLoop.of_engine(engine, engine.params, point)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = linearize(engine.system, engine.params, point, [], ["combustion.lambda_ratio"])
    block = [model.state_names.index(name) for name in LAMBDA_STATES]
    engine_poles = np.linalg.eigvals(model.A[np.ix_(block, block)])
    np.testing.assert_allclose(np.sort_complex(engine_poles),
                               np.sort_complex(control.feedback(loop.open_loop(), 1).poles()), rtol=1e-9)
    assert 1.0 < loop.plant_gain_ratio < 1.1  # λ_0/c: the loop corrects the backflow's 5 % lean error
    with pytest.raises(ParameterError, match="closed λ loop"):
        LambdaLoop.of_engine(presets.load("crossley-cook"), presets.load("crossley-cook").params, point)


def test_bad_delays_and_orders_are_refused():
    with pytest.raises(ParameterError, match="delays_s"):
        margins_against_delay(LambdaLoop(), [0.1, -0.2])
    with pytest.raises(ParameterError, match="pade_orders"):
        margins_against_delay(LambdaLoop(), [0.1], (0,))
