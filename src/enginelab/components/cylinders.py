"""The cylinders as a mean-value air pump and torque source (four-stroke, speed-density)."""

from __future__ import annotations

import jax.numpy as jnp

from ..params import Params, param
from ..physics import cylinder_charge, torque
from .base import Component


class CylindersParams(Params):
    displacement_m3: float = param(2.0e-3, doc="total displacement V_d", gt=0.0)
    peak_volumetric_eff: float = param(0.86, doc="highest volumetric efficiency η_v", gt=0.0, le=1.3)
    peak_volumetric_speed_rad_s: float = param(350.0, doc="speed of the highest η_v", gt=0.0)
    volumetric_droop_ratio: float = param(0.25, doc="fall of η_v at zero and at twice the peak speed", ge=0.0)
    gas_constant_j_kgk: float = param(287.05, doc="gas constant R of the charge", gt=0.0)
    lambda_ratio: float = param(1.0, doc="air-fuel equivalence ratio λ of the charge", gt=0.3, lt=3.0)
    stoichiometric_afr_ratio: float = param(14.66, doc="L_st of the fuel (gasoline, Kiencke eq. 3.16)", gt=0.0)
    lower_heating_value_j_kg: float = param(43.44e6, doc="lower heating value of the fuel", gt=0.0)
    indicated_eff: float = param(0.36, doc="indicated (gross) efficiency η_i", gt=0.0, lt=1.0)
    exhaust_pressure_pa: float = param(1.05e5, doc="exhaust back pressure for the pumping loss", gt=0.0)


class Cylinders(Component):
    """Speed-density air flow (Arifin eq. 14), fuel for λ (Kiencke eq. 3.18) and brake torque
    T_i - (fmep + pmep) V_d/(4π) (see :mod:`enginelab.physics.torque`). The energy released is that
    of the fuel the air can burn: all of it when lean, m_a/L_st when rich."""

    Params = CylindersParams
    inputs = ("speed_rad_s", "manifold_pressure_pa", "manifold_temperature_k")
    outputs = ("air_flow_kg_s", "fuel_flow_kg_s", "volumetric_eff", "torque_nm")

    def output(self, time_s, x, u, p):
        speed, pressure = u["speed_rad_s"], u["manifold_pressure_pa"]
        eta_v = cylinder_charge.volumetric_efficiency(speed, p.peak_volumetric_eff, p.peak_volumetric_speed_rad_s,
                                                      p.volumetric_droop_ratio)
        air_per_cycle = cylinder_charge.air_mass_per_cycle_kg(pressure, u["manifold_temperature_k"],
                                                              p.displacement_m3, eta_v, p.gas_constant_j_kgk)
        fuel_per_cycle = air_per_cycle / (p.lambda_ratio * p.stoichiometric_afr_ratio)
        # when rich, the air limits the fuel that burns
        burnt_per_cycle = air_per_cycle / (jnp.maximum(p.lambda_ratio, 1.0) * p.stoichiometric_afr_ratio)
        losses = torque.friction_mep_pa(speed) + torque.pumping_mep_pa(p.exhaust_pressure_pa, pressure)
        brake = (torque.indicated_torque_nm(burnt_per_cycle, p.lower_heating_value_j_kg, p.indicated_eff)
                 - torque.torque_from_mep_nm(losses, p.displacement_m3))
        return {"air_flow_kg_s": cylinder_charge.flow_from_mass_per_cycle_kg_s(air_per_cycle, speed),
                "fuel_flow_kg_s": cylinder_charge.flow_from_mass_per_cycle_kg_s(fuel_per_cycle, speed),
                "volumetric_eff": eta_v, "torque_nm": brake}
