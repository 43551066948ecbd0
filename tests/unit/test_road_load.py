"""Road load (Arifin et al. eq. 93-94): the SI form against the seed's engineering form, limits, and a
coast-down against its closed-form solution."""

import jax
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from enginelab.physics import road_load as rl


def test_the_si_form_equals_eq_94_in_kw_and_km_h():
    """Eq. 94, P_r[kW] = (2.73 C_r M + 0.0126 C_D A S²) S × 10⁻³ with S in km/h, is eq. 93 for
    g = 9.81 m/s² and ρ = 1.176 kg/m³ (0.0126 = ½ ρ/3.6³ and 2.73 ≈ g/3.6 = 2.725, to its 3 digits).
    A truck of 10 t, C_r 0.01, C_D 0.7, 8 m² at 80 km/h."""
    mass, c_r, c_d, area, speed_km_h = 10_000.0, 0.01, 0.7, 8.0, 80.0
    eq_94_kw = (2.73 * c_r * mass + 0.0126 * c_d * area * speed_km_h ** 2) * speed_km_h * 1e-3
    si_w = rl.road_load_power_w(speed_km_h / 3.6, mass, c_r, c_d, area, 1.176, gravity_m_s2=9.81)
    assert si_w / 1e3 == pytest.approx(eq_94_kw, rel=2e-3)  # eq. 94's constants are rounded to 3 digits
    assert si_w / 1e3 == pytest.approx(21.8 + 36.1, abs=0.1)  # by hand: 21.80 kW rolling + 36.12 kW drag


def test_limits_no_drag_at_rest_and_the_whole_weight_on_a_vertical_climb():
    assert float(rl.aerodynamic_drag_n(0.0, 0.3, 2.2, 1.2)) == 0.0
    assert float(rl.road_load_power_w(0.0, 1500.0, 0.01, 0.3, 2.2, 1.2)) == 0.0
    steep = float(rl.grade_resistance_n(1000.0, 1e12))  # atan → 90°: the full weight
    assert steep == pytest.approx(1000.0 * rl.STANDARD_GRAVITY_M_S2, rel=1e-9)
    # 10 % grade: sin(atan 0.1) = 0.1/√1.01, and rolling acts on cos(atan 0.1) = 1/√1.01 of the weight
    assert float(rl.grade_resistance_n(1000.0, 0.1)) == pytest.approx(9806.65 * 0.1 / np.sqrt(1.01), rel=1e-12)
    assert float(rl.rolling_resistance_n(1000.0, 0.01, 0.1)) == pytest.approx(98.0665 / np.sqrt(1.01), rel=1e-12)


def test_a_coast_down_follows_its_closed_form():
    """With drag and rolling resistance alone, m dv/dt = -(a + b v²) gives
    v(t) = √(a/b) tan(atan(v0 √(b/a)) - t √(ab)/m) until it stops."""
    mass, c_r, c_d, area, rho = 1500.0, 0.01, 0.3, 2.2, 1.2
    a, b = c_r * mass * rl.STANDARD_GRAVITY_M_S2, 0.5 * rho * c_d * area
    v0 = 30.0

    def rhs(t, v):
        return [-float(rl.road_load_force_n(v[0], mass, c_r, c_d, area, rho)) / mass]
    t = np.linspace(0.0, 60.0, 61)
    numeric = solve_ivp(rhs, (0.0, 60.0), [v0], t_eval=t, rtol=1e-10, atol=1e-10).y[0]
    exact = np.sqrt(a / b) * np.tan(np.arctan(v0 * np.sqrt(b / a)) - t * np.sqrt(a * b) / mass)
    np.testing.assert_allclose(numeric, exact, rtol=1e-8)


def test_road_load_differentiates_to_the_closed_form_slope():
    """dP/dS = C_r M g + 3/2 ρ C_D A S² (on the level): by automatic differentiation."""
    slope = jax.grad(lambda s: rl.road_load_power_w(s, 1500.0, 0.01, 0.3, 2.2, 1.2))(20.0)
    assert float(slope) == pytest.approx(0.01 * 1500.0 * rl.STANDARD_GRAVITY_M_S2 + 1.5 * 1.2 * 0.3 * 2.2 * 400.0,
                                         rel=1e-12)
