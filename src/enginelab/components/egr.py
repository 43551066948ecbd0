"""Exhaust-gas recirculation: the valve from the exhaust into the intake manifold, and the split of
the cylinder charge into fresh air and recirculated gas."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import flow


class EgrValveParams(Params):
    max_area_m2: float = param(1.5e-4, doc="open area of the fully open valve", gt=0.0)
    discharge_coefficient_ratio: float = param(0.7, doc="discharge coefficient C_D", gt=0.0, le=1.0)
    exhaust_pressure_pa: float = param(1.05e5, doc="exhaust pressure upstream of the valve", gt=0.0)
    egr_temperature_k: float = param(400.0, doc="temperature of the recirculated gas at the valve (after "
                                     "the EGR cooler)", gt=0.0)
    gas_constant_j_kgk: float = param(287.05, doc="gas constant R of the exhaust gas", gt=0.0)
    heat_capacity_ratio: float = param(1.35, doc="κ of the exhaust gas", gt=1.0, tunable=False)


class EgrValve(Component):
    """ṁ_egr = C_D A u p_ex/√(R ϑ_egr) Ψ(p_m/p_ex) (the orifice of Arifin eq. 8-11) for a command
    u in [0, 1]; a check valve stops flow back into the exhaust when p_m > p_ex."""

    Params = EgrValveParams
    inputs = ("command_frac", "manifold_pressure_pa", "manifold_temperature_k")
    outputs = ("mass_flow_kg_s", "temperature_k")
    input_bounds = {"command_frac": {"ge": 0.0, "le": 1.0}}

    def output(self, time_s, x, u, p):
        area = p.max_area_m2 * jnp.clip(u["command_frac"], 0.0, 1.0)
        mass_flow = flow.orifice_mass_flow_kg_s(area, p.discharge_coefficient_ratio, p.exhaust_pressure_pa,
                                                p.egr_temperature_k, u["manifold_pressure_pa"],
                                                u["manifold_temperature_k"], p.gas_constant_j_kgk,
                                                p.heat_capacity_ratio)
        return {"mass_flow_kg_s": jnp.maximum(mass_flow, 0.0),
                "temperature_k": jnp.zeros_like(mass_flow) + p.egr_temperature_k}


class ChargeDilutionParams(Params):
    pass


class ChargeDilution(Component):
    """The cylinder charge ṁ_cyl of EGR mass fraction x holds (1 - x) ṁ_cyl of fresh air, which
    the fuel can burn, and x ṁ_cyl of recirculated exhaust, which takes up volume but not part in
    combustion (for exhaust of λ ≥ 1 its oxygen is neglected)."""

    Params = ChargeDilutionParams
    inputs = ("charge_flow_kg_s", "egr_frac")
    outputs = ("fresh_air_flow_kg_s", "egr_flow_kg_s")

    def output(self, time_s, x, u, p):
        recirculated = u["egr_frac"] * u["charge_flow_kg_s"]
        return {"fresh_air_flow_kg_s": u["charge_flow_kg_s"] - recirculated, "egr_flow_kg_s": recirculated}
