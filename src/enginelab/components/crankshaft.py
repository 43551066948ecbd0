"""Crankshaft: the engine speed state (Arifin et al. eq. 90, 131)."""

from __future__ import annotations

from ..params import Params, param
from ..physics import crankshaft
from .base import Component


class CrankshaftParams(Params):
    inertia_kg_m2: float = param(0.14, doc="rotating inertia I of engine and flywheel (default: Crossley & Cook)",
                                 gt=0.0)
    friction_nm_s: float = param(0.0, doc="viscous friction coefficient K_f", ge=0.0)
    load_ratio: float = param(1.0, doc="loading coefficient K_l applied to the load torque", ge=0.0)
    initial_speed_rad_s: float = param(209.0, doc="engine speed at t = 0", gt=0.0)


class Crankshaft(Component):
    """I dω/dt = T_engine - K_l T_load - K_f ω."""

    Params = CrankshaftParams
    states = ("speed_rad_s",)
    inputs = ("engine_torque_nm", "load_torque_nm")
    outputs = ("speed_rad_s",)
    feedthrough = False

    def initial_state(self, p):
        return {"speed_rad_s": p.initial_speed_rad_s}

    def rhs(self, time_s, x, u, p):
        return {"speed_rad_s": crankshaft.speed_rate_rad_s2(u["engine_torque_nm"], u["load_torque_nm"],
                                                            x["speed_rad_s"], p.inertia_kg_m2, p.friction_nm_s,
                                                            p.load_ratio)}

    def output(self, time_s, x, u, p):
        return {"speed_rad_s": x["speed_rad_s"]}
