"""Throttle body: plate area from the angle, compressible flow from ambient into the manifold."""

from __future__ import annotations

import math

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import flow


class _OrificeParams(Params):
    leakage_area_m2: float = param(3.0e-6, doc="leakage and idle-bypass area in parallel", ge=0.0)
    discharge_coefficient_ratio: float = param(0.8, doc="discharge coefficient C_D", gt=0.0, le=1.0)
    ambient_pressure_pa: float = param(1.0e5, doc="pressure upstream of the throttle", gt=0.0)
    ambient_temperature_k: float = param(298.0, doc="temperature upstream of the throttle", gt=0.0)
    gas_constant_j_kgk: float = param(287.05, doc="gas constant R of air", gt=0.0)
    heat_capacity_ratio: float = param(1.4, doc="κ of air", gt=1.0, tunable=False)
    laminar_pressure_ratio: float = param(flow.LAMINAR_PRESSURE_RATIO, doc="pressure ratio above which the "
                                          "flow function is continued linearly to zero", gt=0.53, lt=1.0, tunable=False)


class ThrottleParams(_OrificeParams):
    bore_m: float = param(0.060, doc="throttle bore diameter D", gt=0.0)
    shaft_m: float = param(0.008, doc="throttle shaft diameter d", gt=0.0)
    closed_angle_rad: float = param(math.radians(7.0), doc="plate angle ψ0 at which the bore is closed",
                                    ge=0.0, lt=math.pi / 2)


class Throttle(Component):
    """ṁ = C_D (A(θ) + A_leak) p0/√(R ϑ0) Ψ(p_m/p0) (Arifin eq. 1-11), negative for back flow."""

    Params = ThrottleParams
    inputs = ("angle_rad", "manifold_pressure_pa", "manifold_temperature_k")
    outputs = ("mass_flow_kg_s", "area_m2")

    def _open_area_m2(self, angle_rad, p):
        return flow.throttle_open_area_m2(angle_rad, p.bore_m, p.shaft_m, p.closed_angle_rad)

    def output(self, time_s, x, u, p):
        area = self._open_area_m2(u["angle_rad"], p) + p.leakage_area_m2
        mass_flow = flow.orifice_mass_flow_kg_s(area, p.discharge_coefficient_ratio, p.ambient_pressure_pa,
                                                p.ambient_temperature_k, u["manifold_pressure_pa"],
                                                u["manifold_temperature_k"], p.gas_constant_j_kgk,
                                                p.heat_capacity_ratio, p.laminar_pressure_ratio)
        return {"mass_flow_kg_s": mass_flow, "area_m2": area}


class LinearThrottleParams(_OrificeParams):
    area_slope_m2_rad: float = param(3.44e-4, doc="open area per radian of command, A = A_leak + α_1 θ", ge=0.0)


class LinearThrottle(Throttle):
    """:class:`Throttle` whose open area grows linearly with the command, A = α_0 + α_1 θ — the
    throttle (or idle bypass) of Guzzella & Onder's mean-value models."""

    Params = LinearThrottleParams

    def _open_area_m2(self, angle_rad, p):
        return p.area_slope_m2_rad * jnp.maximum(angle_rad, 0.0)
