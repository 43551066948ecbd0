"""The gaseous-fuel path of a CNG engine: gas injectors at the intake and charge backflow."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import gas_injection, injection


class GasInjectorsParams(Params):
    cylinder_count: float = param(4.0, doc="number of cylinders (one gas injection each per cycle)", gt=0.0)
    nozzle_area_m2: float = param(5.0e-6, doc="nozzle area A_noz of one gas injector", gt=0.0)
    discharge_coefficient_ratio: float = param(0.8, doc="discharge coefficient C_D of the nozzle", gt=0.0, le=1.0)
    regulator_offset_pa: float = param(4.0e5, doc="regulator pressure above the manifold (Arifin: 3-5 bar)", gt=0.0)
    gas_temperature_k: float = param(300.0, doc="gas temperature at the regulator", gt=0.0)
    dead_time_s: float = param(1.0e-3, doc="opening delay of the gas injector", ge=0.0)
    choked_frac: float = param(1.0, doc="nozzle model: 1 compressible (choked), 0 Arifin eq. 47 (incompressible)",
                               ge=0.0, le=1.0)


def open_flow_kg_s(p: GasInjectorsParams, manifold_pressure_pa):
    """Flow of one open injector of ``p`` (:func:`enginelab.physics.gas_injection.open_injector_flow_kg_s`)."""
    return gas_injection.open_injector_flow_kg_s(manifold_pressure_pa, p.regulator_offset_pa, p.gas_temperature_k,
                                                 p.nozzle_area_m2, p.discharge_coefficient_ratio, p.choked_frac)


class GasInjectors(Component):
    """Gas delivered for a commanded injection time: ṁ = ṁ_open (t_c - Δt) ω z/(4π) (Arifin eq. 24)."""

    Params = GasInjectorsParams
    inputs = ("injection_time_s", "speed_rad_s", "manifold_pressure_pa")
    outputs = ("gas_flow_kg_s",)

    def output(self, time_s, x, u, p):
        open_flow = open_flow_kg_s(p, u["manifold_pressure_pa"])
        per_injection = injection.injected_fuel_kg(u["injection_time_s"], open_flow, p.dead_time_s)
        return {"gas_flow_kg_s": per_injection * injection.injections_per_s(u["speed_rad_s"], p.cylinder_count)}


class BackflowParams(Params):
    backflow_frac: float = param(0.03, doc="φ: share of the homogeneous charge pushed back during overlap", ge=0.0,
                                 lt=0.5)


class Backflow(Component):
    """Fresh charge pushed back into the manifold during valve overlap (Arifin eq. 48-54), read as a
    mean-value flow: of the inducted air ṁ_a the part φ ζ_f ṁ_a²/(ṁ_a + ṁ_g) returns to the manifold
    (so the manifold loses only the trapped air); the gas pushed back is taken in again at once, so all
    injected gas is trapped. The speed-density air estimate then overstates the trapped air — the
    disturbance Arifin's controller must reject."""

    Params = BackflowParams
    inputs = ("air_flow_kg_s", "gas_flow_kg_s")
    outputs = ("trapped_air_kg_s", "returned_air_kg_s")

    def output(self, time_s, x, u, p):
        air, gas = u["air_flow_kg_s"], u["gas_flow_kg_s"]
        flowing = air + gas > 0.0  # no charge, no backflow (a stalled engine)
        air_or_one = jnp.where(flowing, air, 1.0)
        returned = jnp.where(flowing, gas_injection.backflow_mass_kg(air_or_one, gas, p.backflow_frac) * air_or_one /
                             (air_or_one + gas), 0.0)
        return {"trapped_air_kg_s": air - returned, "returned_air_kg_s": returned}
