"""Fuel table and λ ↔ AFR (Kiencke & Nielsen eq. 3.16-3.18, Arifin et al. Table 1)."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.errors import ParameterError
from enginelab.physics import fuels as f

NAMES = ["gasoline", "diesel", "natural_gas", "methanol", "ethanol", "lpg", "hydrogen"]

# Arifin et al., Table 1 "Conversion table from lambda to AFR": λ, gasoline, alcohol, gas, diesel.
ARIFIN_TABLE_1 = np.array([
    [0.70, 10.3, 4.5, 10.9, 10.2], [0.75, 11.0, 4.8, 11.6, 10.9], [0.80, 11.8, 5.1, 12.4, 11.6],
    [0.85, 12.5, 5.4, 13.2, 12.3], [0.90, 13.2, 5.8, 14.0, 13.1], [0.95, 14.0, 6.1, 14.7, 13.8],
    [1.00, 14.7, 6.4, 15.5, 14.5], [1.05, 15.4, 6.7, 16.3, 15.2], [1.10, 16.2, 7.0, 17.1, 16.0],
    [1.15, 16.9, 7.4, 17.8, 16.7], [1.20, 17.6, 7.7, 18.6, 17.4], [1.25, 18.4, 8.0, 19.4, 18.1],
    [1.30, 19.1, 8.3, 20.2, 18.9], [1.35, 19.8, 8.6, 20.9, 19.6], [1.40, 20.6, 9.0, 21.7, 20.3],
    [1.45, 21.3, 9.3, 22.5, 21.0], [1.50, 22.1, 9.6, 23.3, 21.8], [1.55, 22.8, 9.9, 24.0, 22.5],
    [1.60, 23.5, 10.2, 24.8, 23.2]])
COLUMNS = ["Gasoline", "Alcohol", "Gas", "Diesel"]


# Lower heating values of the source fuels.yaml cites, the U.S. DOE AFDC "Properties of Fuels" table, in
# Btu/lb (1 Btu/lb = 2326 J/kg exactly, International Table Btu); CNG is the AFDC's pipeline gas, not pure methane.
AFDC_LHV_BTU_LB = {"gasoline": 18676, "diesel": 18394, "natural_gas": 20263, "methanol": 8637, "ethanol": 11585,
                   "lpg": 19900, "hydrogen": 51585}
# Liquid densities from the AFDC specific gravities (gasoline: the middle of 0.72-0.78), times 1000 kg/m³.
AFDC_SPECIFIC_GRAVITY = {"gasoline": 0.75, "diesel": 0.85, "methanol": 0.796, "ethanol": 0.794, "lpg": 0.508}


def test_table_holds_every_fuel_with_its_sources_values():
    """H_l = AFDC Btu/lb · 2326 J/kg to the table's 0.01 MJ/kg (e.g. gasoline 18 676·2326 = 43.440 MJ/kg);
    liquid density = AFDC specific gravity · 1000 kg/m³; gas density from the ideal-gas law at 0 °C and
    1.01325 bar, ρ = pM/(R_u T): CH4 101325·0.016043/(8.314463·273.15) = 0.7158, H2 (2.016 g/mol) 0.08994 kg/m³."""
    assert sorted(f.fuels()) == sorted(NAMES)
    for name, btu_per_lb in AFDC_LHV_BTU_LB.items():
        assert f.fuel(name).lower_heating_value_j_kg == pytest.approx(btu_per_lb * 2326.0, abs=5e3), name
    for name, gravity in AFDC_SPECIFIC_GRAVITY.items():
        assert f.fuel(name).density_kg_m3 == pytest.approx(gravity * 1000.0, rel=1e-12), name
    assert f.fuel("natural_gas").density_kg_m3 == pytest.approx(0.7158, abs=5e-4)  # the table gives 3 digits
    assert f.fuel("hydrogen").density_kg_m3 == pytest.approx(0.08994, abs=5e-5)
    for fuel in f.fuels().values():
        assert 0.0 <= fuel.carbon_mass_frac < 0.9


@pytest.mark.parametrize("name", NAMES)
def test_stoichiometric_afr_and_carbon_follow_from_the_formula(name):
    fuel = f.fuel(name)
    assert f.stoichiometric_afr_from_formula(fuel.formula) == pytest.approx(fuel.stoichiometric_afr_ratio, rel=5e-3)
    assert f.carbon_mass_frac_from_formula(fuel.formula) == pytest.approx(fuel.carbon_mass_frac, abs=4e-3)


def test_gasoline_uses_the_seed_value():
    """Kiencke & Nielsen eq. 3.16: L_st = 14.66 for gasoline; CH1.87 gives 14.60 (0.4 % lower)."""
    assert f.fuel("gasoline").stoichiometric_afr_ratio == 14.66
    assert f.stoichiometric_afr_from_formula(f.fuel("gasoline").formula) == pytest.approx(14.60, abs=0.01)


def test_lambda_afr_conversion_is_eq_3_18():
    """Away from λ = 1, where an inverted formula would agree: 20 g of air on 1 g of fuel is
    λ = 20/(14.66·1) = 1.36426 (lean), and λ = 1.2 is AFR = 1.2·14.66 = 17.592."""
    assert f.air_fuel_ratio(1.2, 14.66) == pytest.approx(17.592, rel=1e-12)
    assert f.lambda_from_afr(16.126, 14.66) == pytest.approx(1.1)
    assert f.lambda_from_masses(20e-3, 1e-3, 14.66) == pytest.approx(1.364256, rel=1e-6)


def _fitted_stoichiometric_afr(column):
    """Least-squares L_st of one column of Arifin's Table 1 under AFR = λ L_st (eq. 3.18)."""
    lam, afr = ARIFIN_TABLE_1[:, 0], ARIFIN_TABLE_1[:, 1 + COLUMNS.index(column)]
    return float(lam @ afr / (lam @ lam))


@pytest.mark.parametrize("column", COLUMNS)
def test_arifin_table_1_is_lambda_times_one_stoichiometric_ratio(column):
    lam, afr = ARIFIN_TABLE_1[:, 0], ARIFIN_TABLE_1[:, 1 + COLUMNS.index(column)]
    l_st = _fitted_stoichiometric_afr(column)
    assert np.max(np.abs(f.air_fuel_ratio(lam, l_st) - afr)) <= 0.0501  # the table is rounded to 0.1
    assert np.max(np.abs(f.lambda_from_afr(afr, l_st) - lam)) <= 0.0501 / l_st


def test_arifin_table_1_against_the_fuel_table():
    """Arifin's L_st (fitted to all rows) against ours: gasoline 14.70 vs 14.66 (Kiencke eq. 3.16);
    'Alcohol' 6.40 is methanol (6.47); 'Gas' 15.51 is near LPG/propane (15.68), not methane (17.24);
    diesel 14.51 vs 14.50. All within 1.5 %, except methane, which Arifin's 'Gas' column is not."""
    ours = {"Gasoline": "gasoline", "Alcohol": "methanol", "Gas": "lpg", "Diesel": "diesel"}
    for column, name in ours.items():
        assert f.fuel(name).stoichiometric_afr_ratio == pytest.approx(_fitted_stoichiometric_afr(column), rel=0.015)
    assert f.fuel("natural_gas").stoichiometric_afr_ratio / _fitted_stoichiometric_afr("Gas") > 1.1


def test_unknown_fuel_suggests_a_name():
    with pytest.raises(ParameterError, match="did you mean 'diesel'"):
        f.fuel("diesl")


def test_every_preset_takes_its_fuels_properties_from_the_fuel_table_unless_its_file_cites_others():
    """One source for L_st and H_l: each component of a preset has its fuel's values, except those
    its data file states (idle-4's textbook σ0 = 14.7 and H_l = 42.5 MJ/kg)."""
    stated = set()
    for name in presets.names():
        table = f.fuel(presets.load(name).fuel)
        for row in presets.parameters(name):
            field = row["parameter"].rsplit(".", 1)[-1]
            if field in presets.FUEL_PROPERTIES and row["origin"] == "the preset's file":
                stated.add((name, row["parameter"]))
            elif field in presets.FUEL_PROPERTIES:
                assert row["value"] == pytest.approx(getattr(table, field), rel=1e-15), (name, row)
    assert stated == {("idle-4", "ecu.stoichiometric_afr_ratio"), ("idle-4", "combustion.stoichiometric_afr_ratio"),
                      ("idle-4", "combustion.lower_heating_value_j_kg")}
    idle = presets.load("idle-4").params
    assert idle["combustion"].stoichiometric_afr_ratio == idle["ecu"].stoichiometric_afr_ratio == 14.7
