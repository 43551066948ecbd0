"""A map-based engine: brake torque from its full-load and motoring curves, fuel from a map or an
efficiency curve (:mod:`enginelab.physics.engine_map`); it turns a crankshaft like any engine."""

from __future__ import annotations

import jax.numpy as jnp

from ..params import param
from ..physics import engine_map
from ..physics.fuels import fuel
from .engine_curves import DEFAULT_SPEEDS_RAD_S, CurveEngine, EngineCurveParams

GASOLINE = fuel("gasoline")  # the defaults' fuel
#: torque above the motoring curve within which the fuel is cut in (an engine at its motoring torque burns nothing)
FUEL_CUT_BAND_NM = 1.0


class MappedEngineParams(EngineCurveParams):
    torque_time_constant_s: float = param(0.15, doc="time constant of the torque's response to the pedal", gt=0.0)


class MappedEngine(CurveEngine):
    """Brake torque T follows the demand with a first-order lag (τ dT/dt = T_demand - T); the
    crankshaft gets T less the accessories' load (``shaft_torque_nm``). The demand is the pedal's
    share of the torque range, T_motor + pedal (T_full - T_motor). Below the idle speed an idle
    governor raises the torque at once (by the spark, faster than the air path) in proportion to the
    speed's shortfall. Fuel follows the torque given, and is cut at the motoring torque (overrun).
    Subclasses say how fuel is burnt (:class:`FuelMapEngine`)."""

    states = ("torque_nm",)
    inputs = ("pedal_frac", "speed_rad_s")
    outputs = ("torque_nm", "shaft_torque_nm", "fuel_flow_kg_s", "full_load_torque_nm", "motoring_torque_nm",
               "overspeed_frac")
    feedthrough = {"full_load_torque_nm": ("speed_rad_s",), "motoring_torque_nm": ("speed_rad_s",),
                   "shaft_torque_nm": ("speed_rad_s",), "torque_nm": ("speed_rad_s",),
                   "fuel_flow_kg_s": ("speed_rad_s",), "overspeed_frac": ("speed_rad_s",)}

    def initial_state(self, p):
        return {"torque_nm": 0.0}

    def rhs(self, time_s, x, u, p):
        full, motoring = self.curves_nm(u["speed_rad_s"], p)
        demand = engine_map.torque_demand_nm(u["pedal_frac"], full, motoring)
        return {"torque_nm": engine_map.torque_rate_nm_s(x["torque_nm"], demand, p.torque_time_constant_s)}

    def output(self, time_s, x, u, p):
        full, motoring = self.curves_nm(u["speed_rad_s"], p)
        governor = self.governor_torque_nm(u["speed_rad_s"], motoring, p)
        torque = jnp.clip(jnp.maximum(x["torque_nm"], governor), motoring, full)
        fired = jnp.clip((torque - motoring) / FUEL_CUT_BAND_NM, 0.0, 1.0)  # 0: overrun, fuel cut
        return {"torque_nm": torque, "shaft_torque_nm": torque - self.accessory_torque_nm(u, p),
                "fuel_flow_kg_s": fired * self.fuel_flow_kg_s(u["speed_rad_s"], torque, p),
                "full_load_torque_nm": full, "motoring_torque_nm": motoring,
                "overspeed_frac": self.overspeed_frac(u["speed_rad_s"], p)}

    def fuel_flow_kg_s(self, speed_rad_s, torque_nm, p):
        raise NotImplementedError


class FuelMapEngineParams(MappedEngineParams):
    map_speed_rad_s: tuple = param(DEFAULT_SPEEDS_RAD_S, doc="speeds (rows) of the fuel map", ge=0.0)
    map_torque_nm: tuple = param((-40.0, 0.0, 50.0, 100.0, 150.0, 200.0), doc="brake torques (columns) of the fuel map")
    map_fuel_flow_kg_s: tuple = param(((0.0,) * 6,) * 9, doc="fuel flow at each speed and torque", ge=0.0)


class FuelMapEngine(MappedEngine):
    """A mapped engine whose fuel flow is read from a map over speed and brake torque."""

    Params = FuelMapEngineParams

    def fuel_flow_kg_s(self, speed_rad_s, torque_nm, p):
        return engine_map.mapped_fuel_flow_kg_s(speed_rad_s, torque_nm, p.map_speed_rad_s, p.map_torque_nm,
                                                p.map_fuel_flow_kg_s)


class EfficiencyCurveEngineParams(MappedEngineParams):
    rated_power_w: float = param(130.5e3, doc="power the efficiency curve's power fractions are shares of", gt=0.0)
    power_nodes_frac: tuple = param((0.0, 0.005, 0.015, 0.04, 0.06, 0.1, 0.14, 0.2, 0.4, 0.6, 0.8, 1.0),
                                    doc="brake power as a share of the rated power, where the efficiency is given",
                                    ge=0.0)
    brake_efficiency_frac: tuple = param((0.1, 0.12, 0.16, 0.22, 0.28, 0.33, 0.35, 0.36, 0.35, 0.34, 0.32, 0.3),
                                         doc="brake efficiency at each power share (default: FASTSim's 2012 Ford "
                                         "Fusion)", gt=0.0, le=1.0)
    idle_fuel_power_w: float = param(0.0, doc="fuel power burnt when the engine gives no power", ge=0.0)
    lower_heating_value_j_kg: float = param(GASOLINE.lower_heating_value_j_kg, doc="lower heating value of the fuel",
                                            gt=0.0)


class EfficiencyCurveEngine(MappedEngine):
    """A mapped engine whose fuel power is its brake power over a brake efficiency that depends
    only on the share of rated power, as FASTSim's
    (:func:`enginelab.physics.engine_map.fuel_power_from_efficiency_w`)."""

    Params = EfficiencyCurveEngineParams

    def fuel_flow_kg_s(self, speed_rad_s, torque_nm, p):
        fuel_power = engine_map.fuel_power_from_efficiency_w(torque_nm * speed_rad_s, p.rated_power_w,
                                                             p.power_nodes_frac, p.brake_efficiency_frac,
                                                             p.idle_fuel_power_w)
        return fuel_power / p.lower_heating_value_j_kg
