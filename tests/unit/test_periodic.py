"""The core's periodic steady state by shooting: a forced first-order lag, whose periodic response,
Floquet multiplier and their derivatives are closed forms."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from enginelab.core.component import Component
from enginelab.core.periodic import Trim, floquet_multipliers, periodic_steady_state
from enginelab.core.simulation import Simulation
from enginelab.core.system import System
from enginelab.errors import ParameterError
from enginelab.params import Params, param

#: the forcing's angular frequency, rad/s, and so its period
FREQUENCY_RAD_S = 2.0 * math.pi
PERIOD_S = 1.0


class LagParams(Params):
    rate_per_s: float = param(3.0, doc="the lag's rate a = 1/τ", gt=0.0)
    gain_per_s: float = param(2.0, doc="the forcing's amplitude b")


class ForcedLag(Component):
    """ẋ = -a x + b cos ωt."""

    Params = LagParams
    states = ("value_ratio",)
    outputs = ("value_ratio",)
    feedthrough = False

    def initial_state(self, p):
        return {"value_ratio": 0.0}

    def rhs(self, t, x, u, p):
        return {"value_ratio": -p.rate_per_s * x["value_ratio"] + p.gain_per_s * jnp.cos(FREQUENCY_RAD_S * t)}

    def output(self, t, x, u, p):
        return {"value_ratio": x["value_ratio"]}


def periodic_start(a, b):
    """x_p(0) = a b / (a² + ω²), of x_p(t) = b (a cos ωt + ω sin ωt) / (a² + ω²)."""
    return a * b / (a ** 2 + FREQUENCY_RAD_S ** 2)


@pytest.fixture(scope="module")
def period():
    """One period in 400 RK4 steps (its error about 1e-11 of the response)."""
    return Simulation(System([ForcedLag("lag")]), PERIOD_S / 400, PERIOD_S, output_step_s=PERIOD_S)


def test_the_shooting_finds_the_periodic_response_and_its_multiplier(period):
    p = {"lag": LagParams()}
    found = periodic_steady_state(period, ["lag.value_ratio"], p, {"lag.value_ratio": 1.0})
    assert bool(found.converged)
    assert float(found.start["lag.value_ratio"]) == pytest.approx(periodic_start(3.0, 2.0), rel=1e-9)
    multipliers = floquet_multipliers(period, ["lag.value_ratio"], p, found)
    np.testing.assert_allclose(multipliers, [math.exp(-3.0 * PERIOD_S)], rtol=1e-9)  # e^(-aT)


def test_repeating_the_period_finds_the_same_response_and_a_wrong_method_is_named(period):
    """The fixed-point method (the period repeated until it repeats itself) converges at the rate
    e^(-aT) = 0.05 a period to the same response."""
    p = {"lag": LagParams()}
    found = periodic_steady_state(period, ["lag.value_ratio"], p, {"lag.value_ratio": 1.0}, method="fixed-point")
    assert bool(found.converged)
    assert float(found.start["lag.value_ratio"]) == pytest.approx(periodic_start(3.0, 2.0), rel=1e-9)
    with pytest.raises(ParameterError, match="'chrod'.*did you mean 'chord'"):
        periodic_steady_state(period, ["lag.value_ratio"], p, {"lag.value_ratio": 1.0}, method="chrod")
    with pytest.raises(ParameterError, match="a trim without an update needs the chord method"):
        periodic_steady_state(period, ["lag.value_ratio"], p, {"lag.value_ratio": 1.0}, method="fixed-point",
                              trim=Trim(lambda params, inputs, factor: (params, inputs), lambda params, result: 0.0))


def test_the_periodic_start_is_differentiated_through_the_shooting(period):
    """jacfwd through periodic_steady_state (the implicit-function theorem inside optimistix) is
    the closed form's derivative by a and by b."""

    def start(values):
        p = {"lag": LagParams().replace(rate_per_s=values[0], gain_per_s=values[1])}
        return periodic_steady_state(period, ["lag.value_ratio"], p, {"lag.value_ratio": 1.0}).start["lag.value_ratio"]
    a, b = 3.0, 2.0
    derivatives = jax.jacfwd(start)(jnp.array([a, b]))
    w2 = FREQUENCY_RAD_S ** 2
    np.testing.assert_allclose(derivatives, [b * (w2 - a ** 2) / (a ** 2 + w2) ** 2, a / (a ** 2 + w2)], rtol=1e-8)


def test_a_trim_sets_the_forcing_that_gives_the_asked_for_periodic_start(period):
    """The gain b trimmed (by a factor) until x_p(0) = 0.1: b = 0.1 (a² + ω²)/a, the closed form's."""
    p = {"lag": LagParams()}

    def with_gain(params, inputs, factor):
        return {"lag": params["lag"].replace(gain_per_s=factor * params["lag"].gain_per_s)}, inputs
    found = periodic_steady_state(period, ["lag.value_ratio"], p, {"lag.value_ratio": 1.0},
                                  trim=Trim(with_gain, lambda params, result: result["lag.value_ratio"][-1] - 0.1))
    assert bool(found.converged)
    assert float(found.trimmed) * 2.0 == pytest.approx(0.1 * (3.0 ** 2 + FREQUENCY_RAD_S ** 2) / 3.0, rel=1e-9)
    assert float(found.start["lag.value_ratio"]) == pytest.approx(0.1, rel=1e-9)


def test_a_trim_moved_after_each_period_repeats_with_the_response_at_the_same_forcing(period):
    """The fixed-point method with a trim's update (the gain scaled by how far x(T) is from 0.1
    after each period, as a controller would move it) settles on the closed form's b too."""
    p = {"lag": LagParams()}

    def with_gain(params, inputs, factor):
        return {"lag": params["lag"].replace(gain_per_s=factor * params["lag"].gain_per_s)}, inputs
    trim = Trim(with_gain, lambda params, result: 0.0,
                update=lambda factor, result: factor * 0.1 / result["lag.value_ratio"][-1])
    found = periodic_steady_state(period, ["lag.value_ratio"], p, {"lag.value_ratio": 1.0}, trim=trim,
                                  method="fixed-point")
    assert bool(found.converged)
    assert float(found.trimmed) * 2.0 == pytest.approx(0.1 * (3.0 ** 2 + FREQUENCY_RAD_S ** 2) / 3.0, rel=1e-8)
    assert float(found.start["lag.value_ratio"]) == pytest.approx(0.1, rel=1e-8)
