"""Ideal cycles: process sums against closed forms, ∮p dV and ∫cv dϑ by quadrature, limits, cp(T) closure."""

import jax
import numpy as np
import pytest
from scipy.integrate import quad, simpson

from enginelab.analysis import cycles as C
from enginelab.errors import ParameterError
from enginelab.physics import gas as g
from enginelab.physics import ideal_cycles as ic

ALL = list(C.KINDS)


@pytest.fixture(scope="module", params=ALL)
def constant(request):
    return C.evaluate(request.param)


def test_closed_form_equals_sum_of_processes_to_1e_10(constant):
    assert constant.thermal_eff == pytest.approx(constant.closed_form_eff, abs=1e-10)


_CV = jax.jit(g.cv_j_kgk)


def _temperature_dependent(name):
    params = C.kind(name).params()
    if name == "steam":
        params = params.replace(pressure_ratio=5.0)  # the book's χ = 10 leaves the 3500 K range
    return C.evaluate(name, params, "temperature-dependent")


def _process_ends(result):
    """(ϑ_start, ϑ_end) of every process, from the state table."""
    c = result.cycle
    index = {name: i for i, name in enumerate(c.state_names)}
    return [tuple(float(c.temperature_k[index[s]]) for s in name.split("→")) for name in c.process_names]


def _fit_jump_allowance_j(result):
    """Energy by which the NASA low and high fits of air disagree where they meet (1000 K),
    m R (|Δh/R| + 1000 K·|Δs°/R|) per process that crosses it (zero for constant properties): the
    states of a cp(T) path carry that jump, a quadrature of the smooth cp does not."""
    gas, c = result.gas, result.cycle
    below, at, r = np.nextafter(gas.t_mid_k, 0.0), gas.t_mid_k, float(gas.gas_constant_j_kgk)
    jump_h = abs(float(g.enthalpy_j_kg(gas, at) - g.enthalpy_j_kg(gas, below))) / r
    jump_s = abs(float(g.entropy_j_kgk(gas, at, 1e5) - g.entropy_j_kgk(gas, below, 1e5))) / r
    crossing = sum(min(a, b) < gas.t_mid_k < max(a, b) for a, b in _process_ends(result))
    return crossing * float(c.mass_kg) * r * (jump_h + gas.t_mid_k * jump_s)


def _work_by_quadrature_j(result):
    """∫p dV of every process, by Simpson's rule over 2001 states along ``processes.path``:
    independent of the work formulas of the processes."""
    return np.array([simpson(line["pressure_pa"], x=line["volume_m3"]) for line in result.paths(2001)])


def _check_cyclic_work(result):
    c = result.cycle
    assert float(c.closure_ratio) < 1e-12
    tol = 1e-10 * float(np.abs(c.heat_j).max()) + _fit_jump_allowance_j(result)
    assert float(c.net_work_j) == pytest.approx(_work_by_quadrature_j(result).sum(), abs=tol)  # w = ∮p dV
    assert 0.0 < result.thermal_eff < 1.0 and float(c.net_work_j) > 0.0


def _check_first_law_by_quadrature(result):
    """q of each process = m ∫cv dϑ (quad between its state temperatures) + ∫p dV along its path."""
    c = result.cycle
    work = _work_by_quadrature_j(result)
    tol = 1e-10 * float(np.abs(c.heat_j).max()) + _fit_jump_allowance_j(result)
    for name, (t_a, t_b), q, w in zip(c.process_names, _process_ends(result), np.asarray(c.heat_j), work):
        points = [result.gas.t_mid_k] if min(t_a, t_b) < result.gas.t_mid_k < max(t_a, t_b) else None
        cv_dt = 0.0  # isothermal
        if t_a != t_b:
            cv_dt = quad(lambda t: float(_CV(result.gas, t)), t_a, t_b, points=points, epsabs=0, epsrel=1e-12)[0]
        assert float(q) == pytest.approx(float(c.mass_kg) * cv_dt + w, abs=tol), name


def test_cycle_closes_and_its_net_work_is_the_cyclic_integral_of_p_dv(constant):
    _check_cyclic_work(constant)


def test_heat_of_every_process_is_du_by_quadrature_plus_p_dv_work(constant):
    _check_first_law_by_quadrature(constant)


def test_efficiency_is_below_carnot_between_the_same_extremes(constant):
    c = constant.cycle
    carnot = 1.0 - c.temperature_k.min() / c.temperature_k.max()
    assert constant.thermal_eff <= carnot + 1e-12


@pytest.mark.parametrize("name", ALL)
def test_temperature_dependent_cycles_close_and_their_net_work_is_the_cyclic_integral_of_p_dv(name):
    _check_cyclic_work(_temperature_dependent(name))


@pytest.mark.parametrize("name", ALL)
def test_temperature_dependent_heat_of_every_process_is_du_by_quadrature_plus_p_dv_work(name):
    _check_first_law_by_quadrature(_temperature_dependent(name))


def test_temperature_dependent_otto_heat_input_is_m_times_the_integral_of_cv():
    """q23 (isochoric, w = 0) = m ∫cv dϑ from ϑ2 to ϑ3 with cp(T), by quad."""
    result = _temperature_dependent("otto")
    c = result.cycle
    t2, t3 = (float(c.temperature_k[list(c.state_names).index(s)]) for s in ("2", "3"))
    points = [1000.0] if t2 < 1000.0 < t3 else None
    integral = quad(lambda t: float(_CV(result.gas, t)), t2, t3, points=points, epsabs=0, epsrel=1e-13)[0]
    # exact up to the 1e-10-level mismatch of the NASA low/high fits where they meet at 1000 K
    assert float(c.heat_j[1]) == pytest.approx(float(c.mass_kg) * integral, rel=1e-9)
    assert float(c.heat_input_j) == pytest.approx(float(c.heat_j[1]), rel=1e-15)  # the only heat input


@pytest.mark.parametrize("name", ["otto", "diesel", "seiliger", "brayton"])
def test_cp_rising_with_temperature_lowers_the_efficiency(name):
    """κ falls as T rises, so the real-gas air cycle is less efficient than the air standard."""
    constant, real = C.evaluate(name), C.evaluate(name, properties="temperature-dependent")
    assert real.thermal_eff < constant.thermal_eff - 0.02


@pytest.mark.parametrize("name", ["carnot", "stirling"])
def test_isothermal_cycles_keep_the_carnot_value_with_cp_of_t(name):
    real = C.evaluate(name, properties="temperature-dependent")
    assert real.thermal_eff == pytest.approx(real.closed_form_eff, abs=1e-12)


def test_seiliger_limits_are_otto_and_diesel():
    """Eq. 2.75 becomes 2.71 at ρ = 1 and 2.73 at χ = 1 (Figure 2.13), in closed form and in processes."""
    otto = C.evaluate("otto", C.OttoParams(compression_ratio=14.0, pressure_ratio=2.5))
    diesel = C.evaluate("diesel", C.DieselParams(compression_ratio=14.0, cutoff_ratio=2.2))
    as_otto = C.evaluate("seiliger", C.SeiligerParams(compression_ratio=14.0, pressure_ratio=2.5, cutoff_ratio=1.0))
    as_diesel = C.evaluate("seiliger", C.SeiligerParams(compression_ratio=14.0, pressure_ratio=1.0, cutoff_ratio=2.2))
    assert as_otto.thermal_eff == pytest.approx(otto.thermal_eff, abs=1e-12)
    assert as_diesel.thermal_eff == pytest.approx(diesel.thermal_eff, abs=1e-12)
    assert as_otto.closed_form_eff == pytest.approx(otto.closed_form_eff, abs=1e-15)
    assert as_diesel.closed_form_eff == pytest.approx(diesel.closed_form_eff, abs=1e-15)
    assert float(as_otto.cycle.work_j.sum()) == pytest.approx(float(otto.cycle.work_j.sum()), rel=1e-12)


def test_diesel_efficiency_falls_with_load_and_tends_to_otto():
    eps = 18.0
    etas = [float(ic.diesel_efficiency(eps, rho, 1.4)) for rho in (1.0001, 1.5, 2.0, 3.0)]
    assert np.all(np.diff(etas) < 0)
    assert etas[0] == pytest.approx(float(ic.otto_efficiency(eps, 1.4)), abs=1e-4)


def test_recuperation_beats_the_simple_brayton_only_at_low_pressure_ratio():
    """Eq. 2.82 vs 2.79: both equal when ϑ4 = ϑ2, i.e. ϑ3/ϑ1 = π^(2(κ-1)/κ)."""
    pi_equal = (1400.0 / 300.0) ** (1.4 / 0.8)
    simple = ic.brayton_efficiency(pi_equal, 1.4)
    recuperated = ic.brayton_recuperated_efficiency(pi_equal, 1400.0, 300.0, 1.4)
    assert float(simple) == pytest.approx(float(recuperated), rel=1e-12)
    assert ic.brayton_recuperated_efficiency(4.0, 1400.0, 300.0, 1.4) > ic.brayton_efficiency(4.0, 1.4)


def test_otto_mean_effective_pressure_is_the_closed_form():
    """q_in = m cv ϑ2 (χ - 1) with ϑ2 = ϑ1 ε^(κ-1) and m cv ϑ1 = p1V1/(κ - 1); w = η q_in and
    V_d = V1 (ε - 1)/ε give mep = p1 ε^κ (χ - 1) η_Otto / ((κ - 1)(ε - 1)). Defaults p1 = 1 bar, ε = 10,
    χ = 3, κ = 1.4: η = 1 - 10^-0.4 = 0.601893, mep = 1e5·25.1189·2·0.601893/3.6 = 8.3994 bar."""
    c = C.evaluate("otto").cycle
    eta = 1.0 - 10.0 ** -0.4
    closed = 1e5 * 10.0 ** 1.4 * (3.0 - 1.0) * eta / (0.4 * (10.0 - 1.0))
    assert float(c.mean_effective_pressure_pa) == pytest.approx(closed, rel=1e-12)
    assert float(c.mean_effective_pressure_pa) == pytest.approx(8.3994e5, rel=1e-4)


def test_vmap_over_parameter_sets_matches_single_evaluations():
    eps = np.linspace(4.0, 22.0, 9)
    batch = C.OttoParams(*(np.full(9, v) for v in (1e5, 300.0, 5e-4, 1.4, 287.05)), eps, np.full(9, 3.0))
    cycles, closed = jax.vmap(C.cycle_function("otto"))(batch)
    np.testing.assert_allclose(cycles.thermal_eff, closed, atol=1e-12)
    assert cycles.temperature_k.shape == (9, 4)
    assert float(closed[4]) == pytest.approx(C.evaluate("otto", C.OttoParams(compression_ratio=eps[4])).closed_form_eff)


def test_efficiency_gradient_by_autodiff():
    """dη/dε = (κ-1) ε^(-κ) for Otto, from the process chain by AD."""
    def f(eps):
        return C.cycle_function("otto")(C.OttoParams().replace(compression_ratio=eps))[0].thermal_eff
    assert float(jax.grad(f)(10.0)) == pytest.approx(0.4 * 10.0 ** -1.4, rel=1e-10)


@pytest.mark.parametrize("name, changes, message", [
    ("otto", {"compression_ratio": 1.0}, "compression_ratio = 1.0: must be a finite number > 1"),
    ("carnot", {"t_hot_k": 250.0}, "t_hot_k = 250.0: must be > 300.0 K"),
    ("stirling", {"t_hot_k": 300.0}, "t_hot_k = 300.0: must be > 300.0 K"),
    ("brayton", {"t_hot_k": 500.0}, "pressure_ratio = 10.0: must be < 5.977, the π that compresses"),  # (5/3)^3.5
    ("brayton", {"pressure_ratio": 1e308}, "pressure_ratio = 1e.308: must be < 219.5"),  # (1400/300)^3.5
    ("brayton-recuperated", {"pressure_ratio": 20.0}, "recuperator"),
    ("diesel", {"initial_pressure_pa": -1e5}, "initial_pressure_pa = -100000.0"),
    ("steam", {"cutoff_ratio": 4.0}, "must be < compression_ratio = 3"),
    ("seiliger", {"pressure_ratio": 1.0, "cutoff_ratio": 1.0}, "cannot both be 1"),
])
def test_bad_parameters_name_the_field_and_the_range(name, changes, message):
    with pytest.raises(ParameterError, match=message.replace("(", r"\(").replace(")", r"\)")):
        C.kind(name).params(**changes)


def test_leaving_the_property_range_names_the_state():
    with pytest.raises(ParameterError, match="state 1' temperature_k = 3526.*outside 200-3500 K"):
        C.evaluate("steam", properties="temperature-dependent")


def test_unknown_cycle_and_properties_suggest_names():
    with pytest.raises(ParameterError, match="did you mean 'stirling'"):
        C.kind("sterling")
    with pytest.raises(ParameterError, match="did you mean 'constant'"):
        C.evaluate("otto", properties="constnt")


def test_a_non_finite_result_names_the_quantity_and_the_state():
    from enginelab.errors import SimulationError

    # valid by bounds, but ϑ3 = χ ϑ2 overflows float64 to infinity
    with pytest.raises(SimulationError, match="is not finite at state"):
        C.evaluate("otto", C.OttoParams(compression_ratio=1e308 ** 0.5, pressure_ratio=1e300))


def _random_batch(name, n=256, seed=0):
    """Random valid parameter sets over wide ranges (κ 1.2-1.67, p, T and V of the initial state)."""
    rng = np.random.default_rng(seed)
    u = lambda lo, hi: rng.uniform(lo, hi, n)  # noqa: E731
    common = dict(initial_pressure_pa=u(0.5e5, 3e5), initial_temperature_k=u(250.0, 400.0),
                  initial_volume_m3=u(1e-4, 2e-3), heat_capacity_ratio=u(1.2, 1.67), gas_constant_j_kgk=u(200, 4000))
    eps = u(5.0, 25.0)
    specific = {
        "carnot": dict(t_hot_k=u(500.0, 3000.0), isothermal_ratio=u(1.1, 10.0)),
        "otto": dict(compression_ratio=u(1.5, 25.0), pressure_ratio=u(1.1, 5.0)),
        "diesel": dict(compression_ratio=eps, cutoff_ratio=u(1.1, 4.0)),
        "seiliger": dict(compression_ratio=eps, pressure_ratio=u(1.0, 3.0), cutoff_ratio=u(1.0, 3.0)),
        "brayton": dict(pressure_ratio=u(2.0, 30.0), t_hot_k=u(3000.0, 4000.0)),
        "brayton-recuperated": dict(pressure_ratio=u(1.5, 6.0), t_hot_k=u(2500.0, 4000.0)),
        "stirling": dict(t_hot_k=u(500.0, 2000.0), compression_ratio=u(1.5, 10.0)),
        "steam": dict(compression_ratio=eps, cutoff_ratio=1.1 + u(0.0, 1.0) * (eps - 1.2), pressure_ratio=u(1.1, 12.0)),
    }[name]
    return C.kind(name).params(**common, **specific)


@pytest.mark.parametrize("name", ALL)
def test_closed_form_equals_process_sum_over_random_parameter_sets(name):
    cycles, closed = jax.vmap(C.cycle_function(name))(_random_batch(name))
    np.testing.assert_allclose(cycles.thermal_eff, closed, rtol=0, atol=1e-10)
    assert np.all(cycles.closure_ratio < 1e-11)
    assert np.all((cycles.thermal_eff > 0) & (cycles.thermal_eff < 1))


def test_evaluate_takes_one_cycle_and_points_to_vmap_for_many():
    with pytest.raises(ParameterError, match=r"compression_ratio = 'an array of shape \(2,\)': must be a number in "
                                             r"evaluate \(for many values: jax.vmap"):
        C.evaluate("otto", C.OttoParams(compression_ratio=np.array([8.0, 10.0])))


def test_a_cycle_whose_temperature_overflows_the_property_range_is_bad_input():
    """ε = 10⁶ with cp(T): the compression leaves the NASA polynomials' range and overflows; that is
    the parameters' fault (ParameterError, exit 2), named by the state."""
    with pytest.raises(ParameterError, match="state 2 temperature_k = nan: outside 200-3500 K"):
        C.evaluate("otto", C.OttoParams(compression_ratio=1e6), "temperature-dependent")
