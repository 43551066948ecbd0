"""The turbocharged diesel: pedal-commanded fuel, turbocharger, intercooler, manifolds."""

from __future__ import annotations

from ..components.cylinders import CoupledCombustion, CylinderAir
from ..components.manifold import ChargeAirManifold
from ..components.turbocharger import Compressor, DieselFueling, ExhaustManifold, Intercooler, Turbine, TurboShaft
from ..core.system import System
from .shaft import SPEED, on_shaft


def turbo_diesel_parts() -> tuple[list, dict]:
    """The parts of the mean-value turbocharged diesel and their wiring, without the crankshaft
    they read (``crankshaft.speed_rad_s``) and drive (``combustion.torque_nm``); the input is
    ``fueling.pedal_frac``."""
    speed = SPEED
    connections = {
        "compressor.shaft_speed_rad_s": "turbo.speed_rad_s",
        "compressor.boost_pressure_pa": "intake.pressure_pa",
        "intercooler.inlet_temperature_k": "compressor.outlet_temperature_k",
        "intake.inflow_kg_s": "compressor.mass_flow_kg_s",
        "intake.inflow_temperature_k": "intercooler.outlet_temperature_k",
        "intake.outflow_kg_s": "air.air_flow_kg_s",
        "air.speed_rad_s": speed,
        "air.manifold_pressure_pa": "intake.pressure_pa",
        "air.manifold_temperature_k": "intake.temperature_k",
        "fueling.speed_rad_s": speed,
        "fueling.air_flow_kg_s": "air.air_flow_kg_s",
        "combustion.air_flow_kg_s": "air.air_flow_kg_s",
        "combustion.fuel_flow_kg_s": "fueling.fuel_flow_kg_s",
        "combustion.speed_rad_s": speed,
        "combustion.manifold_pressure_pa": "intake.pressure_pa",
        "combustion.exhaust_pressure_pa": "exhaust.pressure_pa",
        "exhaust.air_flow_kg_s": "air.air_flow_kg_s",
        "exhaust.fuel_flow_kg_s": "fueling.fuel_flow_kg_s",
        "exhaust.outflow_kg_s": "turbine.mass_flow_kg_s",
        "exhaust.intake_temperature_k": "intake.temperature_k",
        "turbine.exhaust_pressure_pa": "exhaust.pressure_pa",
        "turbine.exhaust_temperature_k": "exhaust.temperature_k",
        "turbo.turbine_power_w": "turbine.power_w",
        "turbo.compressor_power_w": "compressor.power_w",
    }
    parts = [DieselFueling("fueling"), Compressor("compressor"), Intercooler("intercooler"),
             ChargeAirManifold("intake"), CylinderAir("air"), CoupledCombustion("combustion"),
             ExhaustManifold("exhaust"), Turbine("turbine"), TurboShaft("turbo")]
    return parts, connections


def turbo_diesel() -> System:
    """Mean-value turbocharged diesel: pedal-commanded fuel with smoke limiter, compressor,
    intercooler, adiabatic intake manifold, speed-density air flow, combustion torque, exhaust
    manifold, turbine with wastegate and turbo shaft, on a crankshaft (inputs ``fueling.pedal_frac``,
    ``crankshaft.load_torque_nm``)."""
    parts, connections = turbo_diesel_parts()
    return on_shaft(parts, connections, ["fueling.pedal_frac"], "turbo-diesel")
