"""Crankshaft: the engine speed state (Arifin et al. eq. 90, 131)."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import crankshaft


class CrankshaftParams(Params):
    inertia_kg_m2: float = param(0.14, doc="rotating inertia I of engine and flywheel (default: Crossley & Cook)",
                                 gt=0.0)
    friction_nm_s: float = param(0.0, doc="viscous friction coefficient K_f", ge=0.0)
    load_ratio: float = param(1.0, doc="loading coefficient K_l applied to the load torque", ge=0.0)
    initial_speed_rad_s: float = param(209.0, doc="engine speed at t = 0", gt=0.0)
    stall_speed_rad_s: float = param(30.0, doc="speed whose crossing from above stalls the engine, which then stops "
                                     "turning (with stall=True; default ≈ 290 rpm, below a combustion engine's lowest "
                                     "running speed; illustrative)", ge=0.0)


class Crankshaft(Component):
    """I dω/dt = T_engine - K_l T_load - K_f ω. Built with ``stall=True``, the speed falling through
    the stall speed is a located event after which the shaft stands still (ω = 0, ``stalled_frac`` = 1,
    ``stall_time_s`` the located time), so that no model is run backwards. (Off by default: the
    event-locating steps make a large engine's compilation about three times longer;
    :func:`enginelab.analysis.engine_runs.run_engine` runs again with it the runs that stall.) Built
    with ``angle=True`` it also turns the crank angle α, dα/dt = ω, for models resolved in crank
    angle (its start is the run's initial state ``crank_angle_rad``)."""

    Params = CrankshaftParams
    states = ("speed_rad_s",)
    inputs = ("engine_torque_nm", "load_torque_nm")
    outputs = ("speed_rad_s",)
    feedthrough = False

    def __init__(self, name: str, sample_period_s: float | None = None, stall: bool = False, angle: bool = False):
        super().__init__(name, sample_period_s)
        if stall:
            self.events, self.discrete_states = {"stall": "falling"}, ("stalled_frac", "stall_time_s")
        if angle:
            self.states, self.outputs = ("speed_rad_s", "crank_angle_rad"), ("speed_rad_s", "crank_angle_rad")

    def initial_state(self, p):
        return {"speed_rad_s": p.initial_speed_rad_s, **({"crank_angle_rad": 0.0} if len(self.states) > 1 else {})}

    def initial_discrete_state(self, p):
        return {"stalled_frac": 0.0, "stall_time_s": 0.0} if self.events else {}

    def rhs(self, time_s, x, u, p):
        rate = crankshaft.speed_rate_rad_s2(u["engine_torque_nm"], u["load_torque_nm"], x["speed_rad_s"],
                                            p.inertia_kg_m2, p.friction_nm_s, p.load_ratio)
        angle = {"crank_angle_rad": x["speed_rad_s"]} if len(self.states) > 1 else {}
        return {"speed_rad_s": jnp.where(x["stalled_frac"] > 0.5, 0.0, rate) if self.events else rate, **angle}

    def output(self, time_s, x, u, p):
        return {name: x[name] for name in self.outputs}

    def event_conditions(self, time_s, x, u, p):
        return {"stall": jnp.where(x["stalled_frac"] > 0.5, 1.0, x["speed_rad_s"] - p.stall_speed_rad_s)}

    def on_event(self, name, time_s, x, d, u, p):
        stopped = {"stalled_frac": jnp.ones_like(d["stalled_frac"]), "stall_time_s": time_s + jnp.zeros_like(
            d["stall_time_s"])}
        return {"speed_rad_s": jnp.zeros_like(x["speed_rad_s"])}, stopped
