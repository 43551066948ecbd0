"""The cylinders of a mean-value four-stroke engine: an air pump, and a torque source."""

from __future__ import annotations

import jax.numpy as jnp

from ..params import Params, param
from ..physics import cylinder_charge, torque
from .base import Component


class CylinderAirParams(Params):
    displacement_m3: float = param(2.0e-3, doc="total displacement V_d", gt=0.0)
    peak_volumetric_eff: float = param(0.86, doc="highest volumetric efficiency η_v", gt=0.0, le=1.3)
    peak_volumetric_speed_rad_s: float = param(350.0, doc="speed of the highest η_v", gt=0.0)
    volumetric_droop_ratio: float = param(0.25, doc="fall of η_v at zero and at twice the peak speed", ge=0.0)
    gas_constant_j_kgk: float = param(287.05, doc="gas constant R of the charge", gt=0.0)


class CylinderAir(Component):
    """Speed-density air flow into the cylinders, ṁ = η_v V_d (ω/4π) p_m/(R ϑ_m) (Arifin eq. 14)."""

    Params = CylinderAirParams
    inputs = ("speed_rad_s", "manifold_pressure_pa", "manifold_temperature_k")
    outputs = ("air_flow_kg_s", "volumetric_eff")

    def output(self, time_s, x, u, p):
        eta_v = cylinder_charge.volumetric_efficiency(u["speed_rad_s"], p.peak_volumetric_eff,
                                                      p.peak_volumetric_speed_rad_s, p.volumetric_droop_ratio)
        flow = cylinder_charge.speed_density_flow_kg_s(u["manifold_pressure_pa"], u["manifold_temperature_k"],
                                                       u["speed_rad_s"], p.displacement_m3, eta_v,
                                                       p.gas_constant_j_kgk)
        return {"air_flow_kg_s": flow, "volumetric_eff": eta_v}


class CombustionParams(Params):
    displacement_m3: float = param(2.0e-3, doc="total displacement V_d", gt=0.0)
    stoichiometric_afr_ratio: float = param(14.66, doc="L_st of the fuel (gasoline, Kiencke eq. 3.16)", gt=0.0)
    lower_heating_value_j_kg: float = param(43.44e6, doc="lower heating value of the fuel", gt=0.0)
    indicated_eff: float = param(0.36, doc="peak indicated (gross) efficiency η_peak", gt=0.0, lt=1.0)
    best_lambda_ratio: float = param(1.05, doc="λ of the highest efficiency", gt=0.0)
    lambda_width_ratio: float = param(1.5, doc="λ - λ_best at which the λ efficiency parabola reaches 0", gt=0.0)
    best_speed_rad_s: float = param(300.0, doc="speed of the highest efficiency", gt=0.0)
    speed_width_rad_s: float = param(1500.0, doc="ω - ω_best at which the speed factor parabola reaches 0",
                                     gt=0.0)
    exhaust_pressure_pa: float = param(1.05e5, doc="exhaust back pressure for the pumping loss", gt=0.0)


class Combustion(Component):
    """λ of the charge (Kiencke eq. 3.18) and brake torque T_i - (fmep + pmep) V_d/(4π)
    (:mod:`enginelab.physics.torque`) with η_i = η_peak η_λ(λ) η_ω(ω); the energy released is that
    of the fuel the air can burn — all of it when lean, ṁ_a/L_st when rich."""

    Params = CombustionParams
    inputs = ("air_flow_kg_s", "fuel_flow_kg_s", "speed_rad_s", "manifold_pressure_pa")
    outputs = ("lambda_ratio", "torque_nm")

    def _efficiency(self, lambda_ratio, u, p):
        return (p.indicated_eff * torque.parabolic_eff(lambda_ratio - p.best_lambda_ratio, p.lambda_width_ratio)
                * torque.parabolic_eff(u["speed_rad_s"] - p.best_speed_rad_s, p.speed_width_rad_s))

    def output(self, time_s, x, u, p):
        air, fuel, speed = u["air_flow_kg_s"], u["fuel_flow_kg_s"], u["speed_rad_s"]
        burnt_per_cycle = jnp.minimum(fuel, air / p.stoichiometric_afr_ratio) * 4.0 * jnp.pi / speed
        lambda_ratio = air / (p.stoichiometric_afr_ratio * jnp.maximum(fuel, 1e-12))  # finite at fuel cut-off
        losses = torque.friction_mep_pa(speed) + torque.pumping_mep_pa(p.exhaust_pressure_pa,
                                                                       u["manifold_pressure_pa"])
        brake = (torque.indicated_torque_nm(burnt_per_cycle, p.lower_heating_value_j_kg,
                                            self._efficiency(lambda_ratio, u, p))
                 - torque.torque_from_mep_nm(losses, p.displacement_m3))
        return {"lambda_ratio": lambda_ratio, "torque_nm": brake}


class SparkCombustionParams(CombustionParams):
    spark_width_rad: float = param(0.8727, doc="spark retard from MBT at which the spark efficiency parabola "
                                   "reaches 0 (50°)", gt=0.0)


class SparkCombustion(Combustion):
    """:class:`Combustion` of a spark-ignition engine, whose efficiency also carries the spark
    factor η_σ(retard from MBT): a retarded spark gives torque up at once, without the manifold's
    delay — the fast path of idle-speed control."""

    Params = SparkCombustionParams
    inputs = (*Combustion.inputs, "spark_retard_rad")

    def _efficiency(self, lambda_ratio, u, p):
        return super()._efficiency(lambda_ratio, u, p) * torque.parabolic_eff(u["spark_retard_rad"], p.spark_width_rad)
