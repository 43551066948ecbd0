"""Ideal-gas properties: relations 2.26-2.28, NASA polynomials against Cantera, range errors."""

import jax
import numpy as np
import pytest

from enginelab.errors import ParameterError
from enginelab.physics import gas as g
from enginelab.physics.fuels import burned_gas, fuel, stoichiometric_afr_from_formula
from enginelab.units import MOLAR_GAS_CONSTANT_J_MOLK

TEMPERATURES_K = np.array([200.0, 300.0, 600.0, 999.0, 1001.0, 1500.0, 2500.0, 3500.0])


def test_constant_property_gas_is_the_air_standard():
    air = g.constant_property_gas(1.4, 287.05)
    assert float(g.cp_j_kgk(air, 500.0)) == pytest.approx(1.4 * 287.05 / 0.4, rel=1e-14)
    assert float(g.cp_j_kgk(air, 2500.0) - g.cv_j_kgk(air, 2500.0)) == pytest.approx(287.05, rel=1e-14)  # eq. 2.27
    assert float(g.heat_capacity_ratio(air, 1234.0)) == pytest.approx(1.4, rel=1e-14)  # eq. 2.28
    assert float(g.enthalpy_j_kg(air, g.REFERENCE_TEMPERATURE_K)) == pytest.approx(0.0, abs=1e-9)


def test_ideal_gas_law_round_trip():
    air = g.air()
    m = g.mass_kg(air, 1.0e5, 300.0, 5e-4)  # eq. 2.1
    assert float(m) == pytest.approx(5.8063e-4, rel=1e-4)  # 1e5·5e-4/(287.045·300) = 50/86113.5 kg
    assert float(g.pressure_pa(air, m, 300.0, 5e-4)) == pytest.approx(1.0e5)
    assert float(g.temperature_k(air, m, 1.0e5, 5e-4)) == pytest.approx(300.0)
    assert float(air.gas_constant_j_kgk) == pytest.approx(287.05, abs=0.01)


def test_air_cp_is_textbook_value_and_rises_with_temperature():
    air = g.air()
    assert float(g.cp_j_kgk(air, 300.0)) == pytest.approx(1005.0, rel=2e-3)
    assert float(g.heat_capacity_ratio(air, 300.0)) == pytest.approx(1.400, abs=2e-3)
    cp = np.asarray(g.cp_j_kgk(air, TEMPERATURES_K[1:]))
    assert np.all(np.diff(cp) > 0)


def test_polynomials_are_continuous_at_the_mid_temperature():
    for gas in (g.air(), burned_gas("gasoline")):
        for prop in (g.cp_j_kgk, g.enthalpy_j_kg):
            below, above = prop(gas, 1000.0 - 1e-9), prop(gas, 1000.0 + 1e-9)
            assert float(above) == pytest.approx(float(below), rel=2e-4)


def test_enthalpy_is_the_integral_of_cp():
    from scipy.integrate import quad

    air = g.air()
    integral, _ = quad(lambda t: float(g.cp_j_kgk(air, t)), 400.0, 2400.0, points=[1000.0])
    assert float(g.enthalpy_j_kg(air, 2400.0) - g.enthalpy_j_kg(air, 400.0)) == pytest.approx(integral, rel=1e-9)


def test_gradients_by_autodiff_match_the_polynomial_derivative():
    air = g.air()
    dh_dt = jax.grad(lambda t: g.enthalpy_j_kg(air, t))(1500.0)
    assert float(dh_dt) == pytest.approx(float(g.cp_j_kgk(air, 1500.0)), rel=1e-12)


def test_outside_the_range_is_a_clear_error_or_nan_under_jit():
    air = g.air()
    with pytest.raises(ParameterError, match="4000.0: must lie in 200-3500 K"):
        g.cp_j_kgk(air, 4000.0)
    assert np.isnan(jax.jit(lambda t: g.cp_j_kgk(air, t))(150.0))


@pytest.fixture(scope="module")
def cantera():
    """Cantera, for the comparisons with it (only these are skipped where it is not installed)."""
    return pytest.importorskip("cantera")


def _cantera_mixture(cantera, file, names, x):
    species = [s for s in cantera.Species.list_from_file(file) if s.name.upper() in {n.upper() for n in names}]
    solution = cantera.Solution(thermo="ideal-gas", species=species)
    solution.TPX = 300.0, 1e5, {s.name: x[n] for s in species for n in x if n.upper() == s.name.upper()}
    return solution


@pytest.mark.parametrize("file, rtol", [("nasa_gas.yaml", 1e-5), ("gri30.yaml", 2.5e-3)])
def test_air_against_cantera(cantera, file, rtol):
    """Same NASA TM-4513 data (nasa_gas.yaml) and independent GRI-Mech 3.0 fits (gri30.yaml, within 0.25 %)."""
    air = g.air()
    ref = _cantera_mixture(cantera, file, list(g.DRY_AIR_MOLE_FRAC), g.DRY_AIR_MOLE_FRAC)
    x = ref.X
    temperatures = TEMPERATURES_K[1:] if file == "gri30.yaml" else TEMPERATURES_K  # GRI N2 starts at 300 K
    s_ref = None
    for t in temperatures:
        ref.TPX = t, 2e5, x
        assert float(g.cp_j_kgk(air, t)) == pytest.approx(ref.cp_mass, rel=rtol)
        assert float(g.enthalpy_j_kg(air, t) - g.enthalpy_j_kg(air, 300.0)) == pytest.approx(
            ref.enthalpy_mass - _h300(ref, x), rel=rtol, abs=30.0)
        s = float(g.entropy_j_kgk(air, t, 2e5)) - ref.entropy_mass  # reference pressures differ by a constant
        s_ref = s if s_ref is None else s_ref
        assert s == pytest.approx(s_ref, abs=rtol * 7000.0)


def _h300(solution, x):
    t, p = solution.TP
    solution.TPX = 300.0, p, x
    h = solution.enthalpy_mass
    solution.TPX = t, p, x
    return h


def test_burned_gas_conserves_mass_and_counts_its_moles():
    """R of the products = R_u n_p / (M_f (1 + L_st)): the products weigh fuel plus air (L_st from the
    fuel formula, fuels.py), and their moles are counted by hand for CH1.87 with a = 1 + 1.87/4 = 1.4675
    mol O2 in 1.4675/0.20946 = 7.006111 mol air: n_p = 1 (CO2 of the fuel) + 0.935 (H2O) + all the air but
    its O2, 7.006111·(1 - 0.20946) = 5.538611, so n_p = 7.473611 mol per 13.89596 g of fuel."""
    products = burned_gas("gasoline")
    stoichiometric = stoichiometric_afr_from_formula(fuel("gasoline").formula)
    expected = MOLAR_GAS_CONSTANT_J_MOLK * 7.473611 / (13.89596e-3 * (1.0 + stoichiometric))
    assert float(products.gas_constant_j_kgk) == pytest.approx(expected, rel=1e-6)  # 286.576 J/(kg·K)


def test_methane_products_are_the_hand_counted_mixture():
    """CH4 + 2 O2 in 2/0.20946 = 9.548362 mol air → CO2 1 + 9.548362·0.00036 = 1.003437, H2O 2,
    N2 9.548362·0.78084 = 7.455743, Ar 9.548362·0.00934 = 0.089182 (no dissociation)."""
    products = g.burned_gas(1.0, 4.0)
    hand = g.mixture({"CO2": 1.003437, "H2O": 2.0, "N2": 7.455743, "Ar": 0.089182}, "CH4 products by hand")
    assert float(products.gas_constant_j_kgk) == pytest.approx(float(hand.gas_constant_j_kgk), rel=1e-6)
    for t in (400.0, 1200.0, 2800.0):
        assert float(g.cp_j_kgk(products, t)) == pytest.approx(float(g.cp_j_kgk(hand, t)), rel=1e-6)


def test_burned_gas_against_cantera(cantera):
    """Cantera's NASA data for the products of CH1.87 counted by hand (see the mass-conservation test):
    CO2 1 + 7.006111·0.00036 = 1.002522, H2O 0.935, N2 7.006111·0.78084 = 5.470652, Ar 7.006111·0.00934
    = 0.065437 mol."""
    gas = burned_gas("gasoline")
    x = {"CO2": 1.002522, "H2O": 0.935, "N2": 5.470652, "Ar": 0.065437}
    ref = _cantera_mixture(cantera, "nasa_gas.yaml", list(x), x)
    for t in (400.0, 1200.0, 2800.0):
        ref.TPX = t, 1e5, ref.X
        assert float(g.cp_j_kgk(gas, t)) == pytest.approx(ref.cp_mass, rel=1e-5)
    assert g.heat_capacity_ratio(gas, 2000.0) < g.heat_capacity_ratio(g.air(), 2000.0) < 1.33
