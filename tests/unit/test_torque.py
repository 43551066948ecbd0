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


# Losses at 300 rad/s = 2864.79 rpm, worked by hand: fmep = 0.97 + 0.15·2.864789 + 0.05·2.864789² = 1.810069 bar,
# pmep = 1.05 - 0.8 = 0.25 bar, so (fmep + pmep) V_d/(4π) = 2.060069e5·2e-3/(4π) = 32.7870 N·m.
LOSS_TORQUE_NM = 32.7870


def test_indicated_torque_is_fuel_energy_times_efficiency_per_two_revolutions():
    """Power balance, no cycle bookkeeping: T_i ω = η ṁ_f H_l with η = 0.36 - 3e-4·300 = 0.27 and
    ṁ_f = 0.02/14.66 = 1.364256e-3 kg/s, so T_i = 0.27·1.364256e-3·43.44e6/300 = 53.3370 N·m and
    T_b = 53.3370 - 32.7870 = 20.5500 N·m."""
    p = Combustion.Params(best_lambda_ratio=1.0, efficiency_slope_s_rad=-3e-4)  # Guzzella & Onder's η_1
    out = Combustion("c").output(0.0, {}, _inputs(), p)
    assert out["torque_nm"] == pytest.approx(20.5500, rel=1e-5)
    assert out["lambda_ratio"] == pytest.approx(1.0, rel=1e-12)


def test_lean_and_rich_mixtures_lose_efficiency_and_rich_ones_burn_only_what_the_air_allows():
    """Best λ 1.0, width 1.5: η_λ(0.8) = η_λ(1.2) = 1 - (0.2/1.5)² = 0.982222. Rich, the fuel burnt is
    capped at ṁ_a/L_st, so T_i,rich/T_i,st = 0.982222; lean, all the fuel burns, 1/1.2 of it:
    T_i,lean/T_i,st = 0.982222/1.2 = 0.818519 (T_i = T_b + 32.7870 N·m of losses)."""
    p, engine = Combustion.Params(best_lambda_ratio=1.0), Combustion("c")
    stoichiometric = engine.output(0.0, {}, _inputs(), p)
    lean = engine.output(0.0, {}, _inputs(fuel_flow_kg_s=0.02 / 14.66 / 1.2), p)
    rich = engine.output(0.0, {}, _inputs(fuel_flow_kg_s=0.02 / 14.66 / 0.8), p)
    assert lean["lambda_ratio"] == pytest.approx(1.2, rel=1e-12) and rich["lambda_ratio"] == pytest.approx(0.8)
    indicated = {name: float(out["torque_nm"]) + LOSS_TORQUE_NM
                 for name, out in (("st", stoichiometric), ("lean", lean), ("rich", rich))}
    assert indicated["st"] == pytest.approx(0.36 * 0.02 / 14.66 * 43.44e6 / 300.0, rel=1e-5)  # 71.1160 N·m
    assert indicated["rich"] / indicated["st"] == pytest.approx(0.982222, rel=1e-5)
    assert indicated["lean"] / indicated["st"] == pytest.approx(0.818519, rel=1e-5)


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
