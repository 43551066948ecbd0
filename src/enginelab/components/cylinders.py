"""The cylinders of a mean-value four-stroke engine: an air pump, and a torque source."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from ..core.component import Component
from ..errors import Problem
from ..params import Params, param, problems_where
from ..physics import cylinder_charge, torque
from ..physics.four_stroke import per_cycle
from ..physics.fuels import fuel

GASOLINE = fuel("gasoline")  # the defaults' fuel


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


class MappedCylinderAirParams(Params):
    displacement_m3: float = param(2.0e-3, doc="total displacement V_d", gt=0.0)
    map_speed_rad_s: tuple = param((100.0, 300.0, 600.0), doc="speeds of the map's rows, increasing", ge=0.0)
    map_pressure_pa: tuple = param((0.2e5, 0.6e5, 1.0e5), doc="manifold pressures of the map's columns, "
                                   "increasing", gt=0.0)
    map_volumetric_eff: tuple = param(((0.70, 0.76, 0.78), (0.80, 0.85, 0.87), (0.74, 0.80, 0.83)),
                                      doc="η_v at each speed (row) and manifold pressure (column); illustrative "
                                      "default", gt=0.0, le=1.5)
    clearance_ratio: float = param(0.0, doc="V_c/V_d of the residual-gas factor (0: off, as for a measured map; a "
                                   "constant of the compiled run, so that a map without it costs no power law)",
                                   ge=0.0, tunable=False)
    exhaust_pressure_pa: float = param(1.0e5, doc="exhaust pressure the residual gas expands from", gt=0.0)
    heat_capacity_ratio: float = param(1.35, doc="κ of the residual gas expansion", gt=1.0, tunable=False)
    gas_constant_j_kgk: float = param(287.05, doc="gas constant R of the charge", gt=0.0)

    def check(self):
        """Axes of at least 2 strictly increasing values, one table row per speed and one column
        per pressure; each entry may carry a batch of parameter sets in its trailing axes."""
        problems = []
        for name in ("map_speed_rad_s", "map_pressure_pa"):
            axis = np.asarray(getattr(self, name))
            if axis.ndim == 0 or axis.shape[0] < 2:
                problems.append(Problem(name, getattr(self, name), "must be a list of at least 2 values"))
            else:
                problems += problems_where(name, axis[1:], np.diff(axis, axis=0) <= 0.0, "must increase strictly")
        table = np.asarray(self.map_volumetric_eff)
        shape = (len(self.map_speed_rad_s), len(self.map_pressure_pa))
        if table.shape[:2] != shape:
            problems.append(Problem("map_volumetric_eff", f"{' × '.join(map(str, table.shape[:2]))} values",
                                    f"must have one row per speed and one column per pressure "
                                    f"({shape[0]} × {shape[1]})"))
        return problems


class MappedCylinderAir(Component):
    """Speed-density air flow with η_v from a map over speed and manifold pressure (Arifin eq. 14
    and 17), times Guzzella & Onder's residual-gas factor λ_lp(p_m): ṁ = η_v(ω, p_m) λ_lp(p_m) V_d
    (ω/4π) p_m/(R ϑ_m). A speed-only map (one law for every pressure) with λ_lp is Guzzella &
    Onder's λ_l = λ_lω(ω) λ_lp(p_m)."""

    Params = MappedCylinderAirParams
    inputs = CylinderAir.inputs
    outputs = CylinderAir.outputs

    def output(self, time_s, x, u, p):
        speed, pressure = u["speed_rad_s"], u["manifold_pressure_pa"]
        eta_v = cylinder_charge.mapped_volumetric_efficiency(speed, pressure, p.map_speed_rad_s, p.map_pressure_pa,
                                                             p.map_volumetric_eff)
        if p.clearance_ratio != 0.0:
            eta_v = eta_v * cylinder_charge.residual_gas_factor(pressure, p.exhaust_pressure_pa, p.clearance_ratio,
                                                                p.heat_capacity_ratio)
        flow = cylinder_charge.speed_density_flow_kg_s(pressure, u["manifold_temperature_k"], speed,
                                                       p.displacement_m3, eta_v, p.gas_constant_j_kgk)
        return {"air_flow_kg_s": flow, "volumetric_eff": eta_v}


class CoupledCombustionParams(Params):
    displacement_m3: float = param(2.0e-3, doc="total displacement V_d", gt=0.0)
    stoichiometric_afr_ratio: float = param(GASOLINE.stoichiometric_afr_ratio, doc="L_st of the fuel (Kiencke eq. "
                                            "3.16; default gasoline's, data/fuels.yaml)", gt=0.0)
    lower_heating_value_j_kg: float = param(GASOLINE.lower_heating_value_j_kg, doc="lower heating value of the fuel "
                                            "(default gasoline's, data/fuels.yaml)", gt=0.0)
    indicated_eff: float = param(0.36, doc="indicated (gross) efficiency η_0 at best λ and spark", gt=0.0, lt=1.0)
    efficiency_slope_s_rad: float = param(0.0, doc="change η_1 of the efficiency per unit speed, η_0 + η_1 ω")
    best_lambda_ratio: float = param(1.05, doc="λ of the highest efficiency", gt=0.0)
    lambda_width_ratio: float = param(1.5, doc="λ - λ_best at which the λ efficiency parabola reaches 0", gt=0.0)
    friction_constant_pa: float = param(0.97e5, doc="fmep = c_0 + c_1 N' + c_2 N'², N' = N/1000 rpm: c_0 "
                                        "(default: Barnes-Moss)", ge=0.0)
    friction_linear_pa: float = param(0.15e5, doc="fmep coefficient c_1 of N'", ge=0.0)
    friction_quadratic_pa: float = param(0.05e5, doc="fmep coefficient c_2 of N'²", ge=0.0)


class CombustionParams(CoupledCombustionParams):
    exhaust_pressure_pa: float = param(1.05e5, doc="exhaust back pressure for the pumping loss", gt=0.0)


class Combustion(Component):
    """λ of the charge (Kiencke eq. 3.18) and brake torque T_i - (fmep + pmep) V_d/(4π)
    (:mod:`enginelab.physics.torque`) with η_i = (η_0 + η_1 ω) η_λ(λ); the energy released is that
    of the fuel the air can burn — all of it when lean, ṁ_a/L_st when rich."""

    Params = CombustionParams
    inputs = ("air_flow_kg_s", "fuel_flow_kg_s", "speed_rad_s", "manifold_pressure_pa")
    outputs = ("lambda_ratio", "torque_nm")

    def _efficiency(self, lambda_ratio, u, p):
        by_speed = jnp.maximum(p.indicated_eff + p.efficiency_slope_s_rad * u["speed_rad_s"], 0.0)
        return by_speed * torque.parabolic_eff(lambda_ratio - p.best_lambda_ratio, p.lambda_width_ratio)

    def _exhaust_pressure_pa(self, u, p):
        return p.exhaust_pressure_pa

    def output(self, time_s, x, u, p):
        air, fuel, speed = u["air_flow_kg_s"], u["fuel_flow_kg_s"], u["speed_rad_s"]
        burnt_per_cycle = per_cycle(jnp.minimum(fuel, air / p.stoichiometric_afr_ratio), speed)
        stoichiometric_air_kg_s = p.stoichiometric_afr_ratio * jnp.maximum(fuel, 1e-12)  # finite at fuel cut-off
        # λ is computed twice in two forms on purpose: a division with several users splits the
        # compiled step into separate XLA:CPU kernels, which made whole runs 2.4x slower
        efficiency = self._efficiency(air * (1.0 / stoichiometric_air_kg_s), u, p)
        friction = torque.friction_mep_pa(speed, p.friction_constant_pa, p.friction_linear_pa,
                                          p.friction_quadratic_pa)
        losses = friction + torque.pumping_mep_pa(self._exhaust_pressure_pa(u, p), u["manifold_pressure_pa"])
        brake = (torque.indicated_torque_nm(burnt_per_cycle, p.lower_heating_value_j_kg, efficiency)
                 - torque.torque_from_mep_nm(losses, p.displacement_m3))
        return {"lambda_ratio": air / stoichiometric_air_kg_s, "torque_nm": brake}


class SparkCombustionParams(CombustionParams):
    spark_width_rad: float = param(0.8727, doc="spark retard from MBT at which the spark efficiency parabola "
                                   "reaches 0 (default 50°)", gt=0.0)


class SparkCombustion(Combustion):
    """:class:`Combustion` of a spark-ignition engine, whose efficiency also carries the spark
    factor η_σ(retard from MBT): a retarded spark gives torque up at once, without the manifold's
    delay — the fast path of idle-speed control."""

    Params = SparkCombustionParams
    inputs = (*Combustion.inputs, "spark_retard_rad")

    def _efficiency(self, lambda_ratio, u, p):
        return super()._efficiency(lambda_ratio, u, p) * torque.parabolic_eff(u["spark_retard_rad"], p.spark_width_rad)


class CoupledCombustion(Combustion):
    """:class:`Combustion` whose pumping loss pmep = p_exhaust - p_intake takes the exhaust pressure
    from the exhaust manifold (an input) instead of a fixed back pressure — for a turbocharged engine,
    where the turbine's back pressure rises with load and boost."""

    Params = CoupledCombustionParams
    inputs = (*Combustion.inputs, "exhaust_pressure_pa")

    def _exhaust_pressure_pa(self, u, p):
        return u["exhaust_pressure_pa"]
