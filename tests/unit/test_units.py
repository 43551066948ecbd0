import math

import pytest

from enginelab import units


def test_suffix_vocabulary_names_units():
    assert units.unit_of("volume_m3") == "m³"
    assert units.unit_of("speed_rad_s") == "rad/s"
    assert units.unit_of("gas_constant_j_kgk") == "J/(kg·K)"
    assert units.unit_of("compression_ratio") == "1"
    assert units.unit_of("friction_nm_s") == "N·m·s"  # the longest suffix that fits, not "s"
    with pytest.raises(ValueError, match="no unit suffix"):
        units.unit_of("volume")


def test_edge_conversions_round_trip():
    assert units.rpm_to_rad_s(60.0) == pytest.approx(2.0 * math.pi)
    assert units.rad_s_to_rpm(units.rpm_to_rad_s(2100.0)) == pytest.approx(2100.0)
    assert units.bar_to_pa(1.013) == pytest.approx(101300.0)
    assert units.celsius_to_k(80.0) == pytest.approx(353.15)
    assert units.rad_to_deg(units.deg_to_rad(30.0)) == pytest.approx(30.0)


@pytest.mark.parametrize("text, unit, expected", [
    ("1.2 bar", "Pa", 1.2e5), ("25 degC", "K", 298.15), ("2000 rpm", "rad/s", 2000 * math.pi / 30),
    ("0.5 L", "m³", 5e-4), ("300", "K", 300.0), ("45 kPa", "Pa", 45e3),
    ("2 mL", "m³", 2e-6), ("2 ML", "m³", 2e3), ("500mbar", "Pa", 5e4), ("5MPa", "Pa", 5e6),  # prefixes keep case
    ("3 cm3", "m³", 3e-6), ("20 N·m", "N·m", 20.0), ("42.5 MJ/kg", "J/kg", 42.5e6), ("7°", "rad", math.radians(7)),
    ("250 g/kWh", "kg/J", 250e-3 / 3.6e6), ("50 %", "1", 0.5)])
def test_parse_quantity(text, unit, expected):
    assert units.parse_quantity(text, unit) == pytest.approx(expected, rel=1e-15)


def test_a_litre_is_exactly_a_thousandth_of_a_cubic_metre():
    """The conversion factors' rounding (2 L = 0.0020000000000000005 m³ in pint) is taken out."""
    assert units.parse_quantity("2.0 L", "m³") == 0.002
    assert units.parse_quantity("3000 rpm", "rad/s") == 3000 * 2 * math.pi / 60


def test_parse_quantity_rejects_wrong_dimension_unknown_units_and_garbage():
    with pytest.raises(ValueError, match="'3 rpm' is not a quantity of Pa"):
        units.parse_quantity("3 rpm", "Pa")
    with pytest.raises(ValueError, match="unit 'Bar' of '0.5 Bar' is unknown"):
        units.parse_quantity("0.5 Bar", "Pa")
    with pytest.raises(ValueError, match="not a number"):
        units.parse_quantity("ten bar", "Pa")
    with pytest.raises(ValueError, match="cannot be read"):
        units.parse_quantity("1 bar 2", "Pa")
