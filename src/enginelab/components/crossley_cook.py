"""The parts of Crossley & Cook's (1991) mean-value SI engine, with the published regressions
of :mod:`enginelab.physics.crossley_cook`."""

from __future__ import annotations

import math

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import crossley_cook as cc


class ThrottleParams(Params):
    ambient_pressure_pa: float = param(1.0e5, doc="pressure upstream of the throttle, P0", gt=0.0)


class Throttle(Component):
    """ṁ_ai = f(θ) g(p_m)."""

    Params = ThrottleParams
    inputs = ("angle_rad", "manifold_pressure_pa")
    outputs = ("mass_flow_kg_s",)
    input_bounds = {"angle_rad": {"ge": 0.0, "le": 1.5708}}  # 0-90°

    def output(self, time_s, x, u, p):
        return {"mass_flow_kg_s": cc.throttle_flow_kg_s(u["angle_rad"], u["manifold_pressure_pa"],
                                                        p.ambient_pressure_pa)}


class ManifoldParams(Params):
    initial_pressure_pa: float = param(cc.INITIAL_MANIFOLD_PRESSURE_PA, doc="manifold pressure at t = 0 "
                                       "(published: 0.543 bar)", gt=0.0)


class Manifold(Component):
    """dp_m/dt = 0.41328 bar/g (ṁ_ai - ṁ_ao)."""

    Params = ManifoldParams
    states = ("pressure_pa",)
    inputs = ("inflow_kg_s", "outflow_kg_s")
    outputs = ("pressure_pa",)
    feedthrough = False

    def initial_state(self, p):
        return {"pressure_pa": p.initial_pressure_pa}

    def rhs(self, time_s, x, u, p):
        return {"pressure_pa": cc.manifold_pressure_rate_pa_s(u["inflow_kg_s"], u["outflow_kg_s"])}

    def output(self, time_s, x, u, p):
        return {"pressure_pa": x["pressure_pa"]}


class PortFlowParams(Params):
    pass


class PortFlow(Component):
    """ṁ_ao(N, p_m), the pumping regression, held at zero where it turns negative: fitted to a
    running engine, its constant term (-0.366 g/s) would pump air out of the cylinders below
    about 8 rad/s (at 0.5 bar) and out of a stalled engine for ever."""

    Params = PortFlowParams
    inputs = ("speed_rad_s", "manifold_pressure_pa")
    outputs = ("mass_flow_kg_s",)

    def output(self, time_s, x, u, p):
        return {"mass_flow_kg_s": jnp.maximum(cc.port_flow_kg_s(u["speed_rad_s"], u["manifold_pressure_pa"]), 0.0)}


_STEADY_CHARGE_KG = float(cc.port_flow_kg_s(cc.INITIAL_SPEED_RAD_S, cc.INITIAL_MANIFOLD_PRESSURE_PA)
                          * math.pi / cc.INITIAL_SPEED_RAD_S)


class InductionParams(Params):
    event_angle_rad: float = param(math.pi, doc="crank angle between intake events (π: four cylinders)", gt=0.0)
    initial_charge_kg: float = param(_STEADY_CHARGE_KG, doc="charge in the pipeline at t = 0 (default: the "
                                     "steady charge at the published initial state)", ge=0.0)


class Induction(Component):
    """Cylinder charge and the induction-to-power delay.

    The port flow is integrated over each intake event (``event_angle_rad`` of crank); the end of
    the event is a located event (the crank angle crossing the event's end), where the charge is
    sampled, and it produces torque one event later (180° crank, as in Crossley & Cook).
    """

    Params = InductionParams
    states = ("crank_angle_rad", "intake_mass_kg")
    discrete_states = ("event_start_rad", "sampled_charge_kg", "delayed_charge_kg")
    inputs = ("speed_rad_s", "mass_flow_kg_s")
    outputs = ("charge_kg",)
    feedthrough = False
    events = {"intake_end": "rising"}

    def initial_state(self, p):
        return {"crank_angle_rad": 0.0, "intake_mass_kg": 0.0}

    def initial_discrete_state(self, p):
        return {"event_start_rad": 0.0, "sampled_charge_kg": p.initial_charge_kg,
                "delayed_charge_kg": p.initial_charge_kg}

    def rhs(self, time_s, x, u, p):
        return {"crank_angle_rad": u["speed_rad_s"], "intake_mass_kg": u["mass_flow_kg_s"]}

    def output(self, time_s, x, u, p):
        return {"charge_kg": x["delayed_charge_kg"]}

    def event_conditions(self, time_s, x, u, p):
        return {"intake_end": x["crank_angle_rad"] - (x["event_start_rad"] + p.event_angle_rad)}

    def on_event(self, name, time_s, x, d, u, p):
        return ({"crank_angle_rad": x["crank_angle_rad"], "intake_mass_kg": jnp.zeros_like(x["intake_mass_kg"])},
                {"event_start_rad": d["event_start_rad"] + p.event_angle_rad, "sampled_charge_kg": x["intake_mass_kg"],
                 "delayed_charge_kg": d["sampled_charge_kg"]})


class TorqueParams(Params):
    air_fuel_ratio: float = param(14.6, doc="air-fuel ratio of the regression", gt=0.0)
    spark_advance_rad: float = param(math.radians(15.0), doc="spark advance σ before TDC (published: 15°)")


class Torque(Component):
    """Brake torque regression T(m_a, AFR, σ, N); the fuel flow follows from the air flow and AFR."""

    Params = TorqueParams
    inputs = ("charge_kg", "speed_rad_s", "air_flow_kg_s")
    outputs = ("torque_nm", "fuel_flow_kg_s")

    def output(self, time_s, x, u, p):
        return {"torque_nm": cc.torque_nm(u["charge_kg"], p.air_fuel_ratio, p.spark_advance_rad, u["speed_rad_s"]),
                "fuel_flow_kg_s": u["air_flow_kg_s"] / p.air_fuel_ratio}
