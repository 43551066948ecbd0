"""Torque from fuel energy: the efficiency factors for λ, spark and speed, friction and pumping."""

import numpy as np
import pytest

from enginelab.components.cylinders import Combustion, CoupledCombustion, SparkCombustion
from enginelab.physics import torque

DEG = np.pi / 180.0


def test_parabolic_factor_is_one_at_the_best_point_symmetric_and_zero_beyond_the_width():
    assert torque.parabolic_eff(0.0, 0.5) == 1.0
    assert torque.parabolic_eff(0.25, 0.5) == pytest.approx(0.75)
    assert torque.parabolic_eff(-0.25, 0.5) == torque.parabolic_eff(0.25, 0.5)
    assert torque.parabolic_eff(0.6, 0.5) == 0.0


def _inputs(**changes):
    air = 0.02
    return {"air_flow_kg_s": air, "fuel_flow_kg_s": air / 14.66, "speed_rad_s": 300.0,
            "manifold_pressure_pa": 0.8e5, **changes}


def test_indicated_torque_is_fuel_energy_times_efficiency_per_two_revolutions():
    p = Combustion.Params(best_lambda_ratio=1.0, efficiency_slope_s_rad=-3e-4)  # Guzzella & Onder's η_1
    u = _inputs()
    out = Combustion("c").output(0.0, {}, u, p)
    fuel_per_cycle = u["fuel_flow_kg_s"] * 4.0 * np.pi / u["speed_rad_s"]
    losses = torque.friction_mep_pa(300.0) + (p.exhaust_pressure_pa - 0.8e5)
    energy = (p.indicated_eff - 3e-4 * 300.0) * fuel_per_cycle * p.lower_heating_value_j_kg
    expected = (energy - losses * p.displacement_m3) / (4 * np.pi)
    assert out["torque_nm"] == pytest.approx(expected, rel=1e-12)
    assert out["lambda_ratio"] == pytest.approx(1.0, rel=1e-12)


def test_lean_and_rich_mixtures_lose_efficiency_and_rich_ones_burn_only_what_the_air_allows():
    p, engine = Combustion.Params(best_lambda_ratio=1.0), Combustion("c")
    stoichiometric = engine.output(0.0, {}, _inputs(), p)["torque_nm"]
    lean = engine.output(0.0, {}, _inputs(fuel_flow_kg_s=0.02 / 14.66 / 1.2), p)["torque_nm"]
    rich = engine.output(0.0, {}, _inputs(fuel_flow_kg_s=0.02 / 14.66 / 0.8), p)["torque_nm"]
    assert lean < stoichiometric and rich < stoichiometric


def test_spark_retard_costs_torque_by_the_spark_factor_and_mbt_changes_nothing():
    p = SparkCombustion.Params()
    base = Combustion("c").output(0.0, {}, _inputs(), p)["torque_nm"]
    at_mbt = SparkCombustion("c").output(0.0, {}, _inputs(spark_retard_rad=0.0), p)["torque_nm"]
    assert at_mbt == base
    losses = SparkCombustion("c").output(0.0, {}, _inputs(spark_retard_rad=p.spark_width_rad), p)["torque_nm"]
    retarded = SparkCombustion("c").output(0.0, {}, _inputs(spark_retard_rad=20 * DEG), p)["torque_nm"]
    factor = 1.0 - (20 * DEG / p.spark_width_rad) ** 2
    assert retarded - losses == pytest.approx(factor * float(base - losses), rel=1e-12)  # indicated part scaled
    assert losses < 0.0  # no indicated torque left: friction and pumping drag


def test_friction_defaults_are_barnes_moss():
    speed = 3000 * np.pi / 30
    assert torque.friction_mep_pa(speed) == pytest.approx((0.97 + 0.15 * 3 + 0.05 * 9) * 1e5, rel=1e-12)
    assert torque.friction_mep_pa(speed, 35e3, 0.0, 0.0) == 35e3  # a constant friction torque


def test_coupled_combustion_takes_its_back_pressure_from_the_exhaust_manifold():
    coupled = CoupledCombustion("c").output(0.0, {}, _inputs(exhaust_pressure_pa=1.9e5), CoupledCombustion.Params())
    fixed = Combustion("c").output(0.0, {}, _inputs(), Combustion.Params(exhaust_pressure_pa=1.9e5))
    assert coupled["torque_nm"] == pytest.approx(float(fixed["torque_nm"]), rel=1e-12)
    assert "exhaust_pressure_pa" not in CoupledCombustion.Params.field_names()  # no fixed value to confuse
