"""Every worked example of Kiencke & Nielsen (2005), chapter 2, with the book's printed number
(the seed text kiencke-nielsen-automotive-control-ch1-3.txt; its page numbers are mostly lost, so
each test names the section and the equation or table the number is printed at).

Where the printed example is wrong, the test says why and asserts the correct value, worked from
the book's own process list or a closed form, never a number read off enginelab.
"""

import numpy as np
import pytest

from enginelab.analysis import cycles as C
from enginelab.physics import ideal_cycles as ic
from enginelab.physics import performance as perf
from enginelab.physics.processes import GasState
from enginelab.units import celsius_to_k, rpm_to_rad_s


def test_carnot_example_2_67_2_68():
    """Section 2.1.4, after eq. 2.66: ϑ1 = 2800 K, ϑ3 = 300 K (eq. 2.67-2.68) give, the book
    prints, η = 0.89 and ε = 266 (κ = 1.4). The process chain's isentropic volume ratio V4/V1 is
    the closed form (ϑ1/ϑ3)^(1/(κ-1)) = (28/3)^2.5 = 266.1, and its η is 1 - ϑ3/ϑ1 = 25/28."""
    assert float(ic.carnot_efficiency(2800.0, 300.0)) == pytest.approx(0.89, abs=0.005)
    assert float(ic.carnot_compression_ratio(2800.0, 300.0, 1.4)) == pytest.approx(266.0, abs=0.5)
    result = C.evaluate("carnot", C.CarnotParams(t_hot_k=2800.0))
    volumes = dict(zip(result.cycle.state_names, result.cycle.volume_m3))
    assert volumes["4"] / volumes["1"] == pytest.approx(266.0, abs=0.5)  # the printed ε
    assert volumes["4"] / volumes["1"] == pytest.approx((2800.0 / 300.0) ** 2.5, rel=1e-12)
    assert result.thermal_eff == pytest.approx(0.89, abs=0.005)  # the printed η
    assert result.thermal_eff == pytest.approx(25.0 / 28.0, rel=1e-12)


def test_otto_example_after_2_71():
    """Section 2.2.1, after eq. 2.71: ε = 11, κ = 1.4 give, the book prints, η_th = 0.617."""
    assert float(ic.otto_efficiency(11.0, 1.4)) == pytest.approx(0.617, abs=5e-4)
    assert C.evaluate("otto", C.OttoParams(compression_ratio=11.0)).thermal_eff == pytest.approx(0.617, abs=5e-4)


def test_stirling_example_2_84_is_printed_with_celsius():
    """Section 2.3.2, eq. 2.84: the book prints η = 0.87 for 80 °C / 600 °C, which is 1 - 80/600
    computed in °C. Eq. 2.83, η = 1 - ϑ3/ϑ1, needs absolute temperatures: 1 - 353.15/873.15 = 0.596."""
    assert 1.0 - 80.0 / 600.0 == pytest.approx(0.87, abs=0.005)  # how the printed value arises
    t_cold, t_hot = celsius_to_k(80.0), celsius_to_k(600.0)
    assert (t_cold, t_hot) == pytest.approx((353.15, 873.15), abs=1e-12)
    assert float(ic.stirling_efficiency(t_hot, t_cold)) == pytest.approx(1.0 - 353.15 / 873.15, rel=1e-12)
    result = C.evaluate("stirling", C.StirlingParams(initial_temperature_k=t_cold, t_hot_k=t_hot))
    assert result.thermal_eff == pytest.approx(1.0 - 353.15 / 873.15, rel=1e-12)


def test_stirling_experimental_efficiency_2_85_is_below_the_ideal():
    """Experimental 0.35-0.40 at 40-80 °C / 600-650 °C lies well below the ideal cycle."""
    ideal = [float(ic.stirling_efficiency(celsius_to_k(h), celsius_to_k(c))) for h in (600, 650) for c in (40, 80)]
    assert min(ideal) > 0.40


def _steam_by_the_books_processes(compression, cutoff, pressure_ratio, kappa):
    """η of the steam cycle summed from the heats section 2.3.3 lists process by process, for
    m R = 1 and ϑ1 = 1 (c_v = 1/(κ-1)): q11' = c_v(ϑ1' - ϑ1) with ϑ1' = χ ϑ1, q1'2 = ϑ1' ln ρ,
    then ϑ3 = ϑ2 (ρ/ε)^(κ-1) (isentropic 2→3), q33' = c_v(ϑ3' - ϑ3), ϑ3' = ϑ4 and
    q3'4 = ϑ4 ln(1/ρ) (V4 = V3/ρ), where the isentrope 4→1 gives ϑ4 = ϑ1 (V1/V4)^(κ-1)."""
    cv, t1 = 1.0 / (kappa - 1.0), 1.0
    t2 = pressure_ratio * t1
    t3 = t2 * (cutoff / compression) ** (kappa - 1.0)
    t4 = t1 * (cutoff / compression) ** (kappa - 1.0)
    heat_in = cv * (t2 - t1) + t2 * np.log(cutoff)
    heat_out = cv * (t4 - t3) + t4 * np.log(1.0 / cutoff)
    return 1.0 + heat_out / heat_in


def test_steam_example_2_87_derived_formula():
    """Section 2.3.3, eq. 2.87: ρ = 2, χ = 10 give, the book prints, η = 1 - 1.065/ε^(κ-1), which
    is 0.31 at ε = 3 and κ = 1.4.

    The printed eq. 2.86 is damaged, and so is its example: the heats of the book's six processes
    summed (:func:`_steam_by_the_books_processes`) give η = 0.330 at ε = 3, a coefficient of
    ε^(κ-1)(1 - η) = 1.0398, not 1.065 (2.4 % too large, η 0.314). The closed form and the process
    chain agree with that sum to 1e-14."""
    assert 1.0 - 1.065 / 3 ** 0.4 == pytest.approx(0.31, abs=0.005)  # the printed pair is self-consistent
    summed = _steam_by_the_books_processes(3.0, 2.0, 10.0, 1.4)
    assert summed == pytest.approx(0.330, abs=5e-4)
    assert 3 ** 0.4 * (1.0 - summed) == pytest.approx(1.0398, abs=1e-4)
    assert 3 ** 0.4 * (1.0 - summed) != pytest.approx(1.065, abs=0.02)
    eta = float(ic.steam_efficiency(3.0, 2.0, 10.0, 1.4))
    assert eta == pytest.approx(summed, abs=1e-14)
    result = C.evaluate("steam", C.SteamParams(compression_ratio=3.0, cutoff_ratio=2.0, pressure_ratio=10.0))
    assert result.thermal_eff == pytest.approx(summed, abs=1e-14)
    for eps, rho, chi in ((6.0, 1.5, 4.0), (10.0, 3.0, 20.0)):  # the closed form away from the example too
        assert float(ic.steam_efficiency(eps, rho, chi, 1.4)) == pytest.approx(
            _steam_by_the_books_processes(eps, rho, chi, 1.4), abs=1e-14)


def test_steam_cycle_follows_the_process_description():
    """ϑ1' = ϑ2 = χ ϑ1 (isochoric admission), V1' = V1, V3' = V3, ϑ3' = ϑ4 (section 2.3.3)."""
    c = C.evaluate("steam").cycle
    s = {n: i for i, n in enumerate(c.state_names)}
    t, v, p = c.temperature_k, c.volume_m3, c.pressure_pa
    assert t[s["1'"]] == pytest.approx(10.0 * t[s["1"]]) and t[s["2"]] == pytest.approx(t[s["1'"]])
    assert p[s["1'"]] / p[s["1"]] == pytest.approx(10.0)
    assert v[s["2"]] / v[s["1"]] == pytest.approx(2.0) and v[s["3"]] / v[s["4"]] == pytest.approx(2.0)
    assert v[s["3"]] / v[s["1"]] == pytest.approx(3.0) and t[s["3'"]] == pytest.approx(t[s["4"]])


def test_diesel_loses_to_otto_at_equal_compression_figure_2_13():
    for eps in (8.0, 14.0, 20.0):
        assert float(ic.diesel_efficiency(eps, 2.0, 1.4)) < float(ic.seiliger_efficiency(eps, 1.5, 2.0, 1.4)) \
            < float(ic.otto_efficiency(eps, 1.4))


@pytest.mark.parametrize("engine, mean_speed, specific_work_j_cm3, stroke_cm, printed_kw_dm3", [
    ("car engine", 15.0, 1.6, 8.0, 75.0),
    ("truck engine", 11.0, 1.9, 14.0, 37.0),
    ("big four-stroke diesel", 9.0, 2.0, 32.0, 14.0),
])
def test_table_2_1_specific_power(engine, mean_speed, specific_work_j_cm3, stroke_cm, printed_kw_dm3):
    """P_e/V_d = w_e s̄ / (8 r) (eq. 2.78) reproduces the four-stroke rows of Table 2.1 (section 2.2.4)
    as printed: 75, 37 and 14 kW/dm³."""
    value = perf.specific_power_w_m3(specific_work_j_cm3 * 1e6, mean_speed, stroke_cm / 100.0) / 1e6
    assert value == pytest.approx(printed_kw_dm3, abs=0.5)


def test_table_2_1_two_stroke_row():
    """Table 2.1's big two-stroke diesel (s̄ = 7 m/s, w_e = 1.8 J/cm³, 2r = 60 cm): its printed value
    is illegible in the seed. Eq. 2.78 as printed (four-stroke) gives 1.8 J/cm³ · 7 m/s / (8 · 30 cm)
    = 5.25 kW/dm³ by hand; a two-stroke fires every revolution, twice as often: 10.5 kW/dm³."""
    four = perf.specific_power_w_m3(1.8e6, 7.0, 0.6) / 1e6
    two = perf.specific_power_w_m3(1.8e6, 7.0, 0.6, strokes=2) / 1e6
    assert four == pytest.approx(5.25, rel=1e-12) and two == pytest.approx(10.5, rel=1e-12)


def test_power_and_mean_piston_speed_2_76_2_77():
    """Eq. 2.76-2.77: a 0.5 L four-stroke cylinder at 6000 rpm (100 rev/s, 50 cycles/s) with
    w_e = 1.6 J/cm³ gives 800 J · 50/s = 40 kW; stroke 8 cm gives s̄ = 2 · 0.08 m · 100/s = 16 m/s."""
    omega = rpm_to_rad_s(6000.0)
    assert perf.mean_piston_speed_m_s(omega, 0.08) == pytest.approx(16.0)
    power = perf.effective_power_w(1.6e6, 5e-4, omega)
    assert power == pytest.approx(40e3, rel=1e-12)
    assert power / 5e-4 == pytest.approx(perf.specific_power_w_m3(1.6e6, 16.0, 0.08))


def test_isobaric_work_fraction_of_heat_is_0_29_for_air():
    """Section 2.1.3, after eq. 2.35: dw/dq = (κ-1)/κ, 'which is 0.29 for air' (2/7 at κ = 1.4)."""
    from enginelab.physics import gas as g
    from enginelab.physics.processes import isobaric

    p = isobaric(g.constant_property_gas(1.4), GasState(1e5, 1e-3, 300.0), 400.0)
    assert float(p.work_j / p.heat_j) == pytest.approx(0.29, abs=0.005)
    assert float(p.work_j / p.heat_j) == pytest.approx(2.0 / 7.0, rel=1e-12)
