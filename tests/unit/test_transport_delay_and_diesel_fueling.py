"""The Padé transport delay and the sensor lag; the diesel's governor and smoke limiter."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from enginelab.physics import diesel_fueling, transport_delay


def test_the_pade_delay_lags_a_slow_sine_by_the_delay():
    """For ωT = 0.1 the first-order Padé approximant's phase is 2 atan(ωT/2) = ωT (1 - (ωT)²/12 …)
    and its gain 1: the output is sin(ω(t - T)) to about (ωT)³/12 ≈ 1e-4."""
    delay_s = 0.05
    omega = 0.1 / delay_s

    def rhs(t, z):
        return [transport_delay.pade_state_rate(z[0], np.sin(omega * t), delay_s)]
    t = np.linspace(0.0, 20.0, 4001)
    z = solve_ivp(rhs, (0.0, 20.0), [0.0], t_eval=t, rtol=1e-10, atol=1e-12).y[0]
    late = t > 5.0  # after the start-up transient (time constant T/2)
    delayed = transport_delay.pade_delayed(z[late], np.sin(omega * t[late]))
    assert np.max(np.abs(delayed - np.sin(omega * (t[late] - delay_s)))) < 2e-4


def test_a_first_order_sensor_reaches_63_percent_in_one_time_constant():
    solution = solve_ivp(lambda t, y: [transport_delay.first_order_rate(y[0], 1.0, 0.1)], (0.0, 0.1), [0.0],
                         rtol=1e-10, atol=1e-12)
    assert solution.y[0, -1] == pytest.approx(1.0 - np.exp(-1.0), rel=1e-8)


def test_the_droop_governor_cuts_the_fuel_between_rated_speed_and_high_idle():
    speeds = np.array([100.0, 219.9, 230.4, 240.9, 300.0])
    np.testing.assert_allclose(diesel_fueling.droop_governor_frac(speeds, 219.9, 240.9), [1.0, 1.0, 0.5, 0.0, 0.0])


def test_the_smoke_limiter_holds_lambda_at_its_limit():
    """Fuel at the limit burns at λ = ṁ_a/(L_st ṁ_f) = λ_smoke (Kiencke & Nielsen eq. 3.18)."""
    air_kg_s, afr = 0.3, 14.5
    limited = diesel_fueling.smoke_limited_fuel_flow_kg_s(air_kg_s, afr, 1.3)
    assert air_kg_s / (afr * limited) == pytest.approx(1.3, rel=1e-15)


def test_the_demanded_fuel_is_the_fuel_per_cycle_at_one_cycle_every_two_revolutions():
    """1 g per cycle at 2100 rpm: 1050 cycles a minute, 17.5 g/s; half the pedal, half of it."""
    speed_rad_s = 2100.0 * np.pi / 30.0
    assert diesel_fueling.demanded_fuel_flow_kg_s(1.0, 1e-3, speed_rad_s, 1.0) == pytest.approx(17.5e-3, rel=1e-12)
    assert diesel_fueling.demanded_fuel_flow_kg_s(0.5, 1e-3, speed_rad_s, 1.0) == pytest.approx(8.75e-3, rel=1e-12)
