"""What a powertrain controller knows an engine by: its full-load and motoring torque curves, its
idle governor, its accessories' load and its speed limit; and the part that makes a mean-value
engine answer a vehicle's controller through them (:class:`MeanValueEngineInterface`)."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import engine_map
from ..units import rpm_to_rad_s

#: the speeds of the default curves and map (illustrative)
DEFAULT_SPEEDS_RAD_S = tuple(rpm_to_rad_s(n) for n in (800, 1000, 1500, 2000, 3000, 4000, 5000, 6000, 6500))


class EngineCurveParams(Params):
    curve_speed_rad_s: tuple = param(DEFAULT_SPEEDS_RAD_S, doc="speeds of the full-load and motoring curves", ge=0.0)
    full_load_torque_nm: tuple = param((120.0, 140.0, 165.0, 180.0, 190.0, 195.0, 190.0, 170.0, 150.0),
                                       doc="brake torque at full load at the curve's speeds (illustrative)", gt=0.0)
    motoring_torque_nm: tuple = param((-12.0, -13.0, -15.0, -17.0, -21.0, -26.0, -31.0, -37.0, -40.0),
                                      doc="brake torque of the unfired engine, fuel cut (illustrative)", le=0.0)
    idle_speed_rad_s: float = param(rpm_to_rad_s(750.0), doc="speed the idle governor holds", gt=0.0)
    idle_gain_nm_s: float = param(20.0, doc="idle governor: torque per rad/s below the idle speed", ge=0.0)
    accessory_power_w: float = param(0.0, doc="power the accessories (alternator, pumps) take from the crankshaft",
                                     ge=0.0)
    rated_speed_rad_s: float = param(rpm_to_rad_s(6500.0), doc="highest speed allowed; above it is over-speed, and "
                                     "the rev limiter cuts the fuel", gt=0.0)
    limiter_band_rad_s: float = param(rpm_to_rad_s(100.0), doc="speed above the rated speed over which the rev "
                                      "limiter brings the full-load torque down to the motoring torque", gt=0.0)


class CurveEngine(Component):
    """Base of the engines a vehicle's controller drives by the pedal's share of the torque range
    between the motoring and full-load curves (:func:`~enginelab.physics.engine_map.torque_demand_nm`)."""

    input_bounds = {"pedal_frac": {"ge": 0.0, "le": 1.0}}

    @staticmethod
    def curves_nm(speed_rad_s, p):
        """The full-load and motoring torques at this speed, the full-load torque brought down to
        the motoring torque over the limiter's band above the rated speed (the rev limiter)."""
        full = engine_map.curve_torque_nm(speed_rad_s, p.curve_speed_rad_s, p.full_load_torque_nm)
        motoring = engine_map.curve_torque_nm(speed_rad_s, p.curve_speed_rad_s, p.motoring_torque_nm)
        cut = jnp.clip((speed_rad_s - p.rated_speed_rad_s) / p.limiter_band_rad_s, 0.0, 1.0)
        return full - cut * (full - motoring), motoring

    @staticmethod
    def governor_torque_nm(speed_rad_s, motoring_torque_nm, p):
        """The idle governor's torque: the motoring torque plus the gain times the shortfall below idle."""
        return motoring_torque_nm + p.idle_gain_nm_s * (p.idle_speed_rad_s - speed_rad_s)

    @staticmethod
    def accessory_torque_nm(u, p):
        """The accessories' load, P_acc / ω (ω held above 1 rad/s)."""
        return p.accessory_power_w / jnp.maximum(u["speed_rad_s"], 1.0)

    @staticmethod
    def overspeed_frac(speed_rad_s, p):
        return jnp.where(speed_rad_s > p.rated_speed_rad_s, 1.0, 0.0)


class MeanValueEngineInterface(CurveEngine):
    """A mean-value engine's face to a vehicle's controller: the engine's steady torque curves (the
    engine control unit's torque model) for the controller to turn a torque into a pedal, and the
    pedal passed on to the engine's fuel command (``fuel_pedal_frac``), raised by the idle governor
    below the idle speed. The brake torque and the fuel flow are the engine's own (its combustion's
    and its fuel command's), so that the turbo lag and the smoke limiter of a turbo-diesel reach
    the wheels; the curves only say what the engine gives at steady state."""

    Params = EngineCurveParams
    inputs = ("pedal_frac", "speed_rad_s", "combustion_torque_nm", "injected_fuel_flow_kg_s")
    outputs = ("fuel_pedal_frac", "torque_nm", "shaft_torque_nm", "fuel_flow_kg_s", "full_load_torque_nm",
               "motoring_torque_nm", "overspeed_frac")
    feedthrough = {"fuel_pedal_frac": ("pedal_frac", "speed_rad_s"), "torque_nm": ("combustion_torque_nm",),
                   "shaft_torque_nm": ("combustion_torque_nm", "speed_rad_s"),
                   "fuel_flow_kg_s": ("injected_fuel_flow_kg_s",), "full_load_torque_nm": ("speed_rad_s",),
                   "motoring_torque_nm": ("speed_rad_s",), "overspeed_frac": ("speed_rad_s",)}

    def output(self, time_s, x, u, p):
        speed = u["speed_rad_s"]
        full, motoring = self.curves_nm(speed, p)
        governor = engine_map.pedal_for_torque_frac(self.governor_torque_nm(speed, motoring, p), full, motoring)
        torque = u["combustion_torque_nm"]
        return {"fuel_pedal_frac": jnp.maximum(u["pedal_frac"], governor), "torque_nm": torque,
                "shaft_torque_nm": torque - self.accessory_torque_nm(u, p),
                "fuel_flow_kg_s": u["injected_fuel_flow_kg_s"], "full_load_torque_nm": full,
                "motoring_torque_nm": motoring, "overspeed_frac": self.overspeed_frac(speed, p)}
