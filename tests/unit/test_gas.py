"""Ideal-gas properties: relations 2.26-2.28, NASA polynomials against Cantera, range errors."""

import jax
import numpy as np
import pytest

from enginelab.errors import ParameterError
from enginelab.physics import gas as g
from enginelab.physics.fuels import burned_gas, fuel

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


def _formula(name):
    f = fuel(name).formula
    return {"carbon_atoms": f["C"], "hydrogen_atoms": f["H"], "oxygen_atoms": f["O"]}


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


def test_burned_gas_against_cantera(cantera):
    gas = burned_gas("gasoline")
    f = _formula("gasoline")
    o2 = f["carbon_atoms"] + f["hydrogen_atoms"] / 4
    air_moles = o2 / g.DRY_AIR_MOLE_FRAC["O2"]
    x = {"CO2": f["carbon_atoms"] + air_moles * g.DRY_AIR_MOLE_FRAC["CO2"], "H2O": f["hydrogen_atoms"] / 2,
         "N2": air_moles * g.DRY_AIR_MOLE_FRAC["N2"], "Ar": air_moles * g.DRY_AIR_MOLE_FRAC["Ar"]}
    ref = _cantera_mixture(cantera, "nasa_gas.yaml", list(x), x)
    for t in (400.0, 1200.0, 2800.0):
        ref.TPX = t, 1e5, ref.X
        assert float(g.cp_j_kgk(gas, t)) == pytest.approx(ref.cp_mass, rel=1e-5)
    assert g.heat_capacity_ratio(gas, 2000.0) < g.heat_capacity_ratio(g.air(), 2000.0) < 1.33
