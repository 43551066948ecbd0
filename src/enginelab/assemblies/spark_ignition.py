"""Throttled spark-ignition engines: port-injected gasoline (si-2l, with or without EGR), the
CNG-converted engine of Arifin et al., and the four-state idle-speed engine."""

from __future__ import annotations

from ..components.cylinders import CylinderAir, MappedCylinderAir, SparkCombustion
from ..components.ecu import EgrAirEstimate, FeedforwardFuelControl, FuelControl, GasControl, IdleSpeedControl
from ..components.egr import ChargeDilution, EgrValve
from ..components.fuel import FuelFilm, Injectors, LambdaSensor
from ..components.gas import Backflow, GasInjectors
from ..components.manifold import EgrManifold, IsothermalManifold
from ..components.throttle import LinearThrottle, Throttle
from ..core.system import System
from .shaft import SPEED, on_shaft


def _throttled_engine(speed: str, trapped_air: str, fuel: str, manifold_outflow: str | None = None) -> dict[str, str]:
    """Connections every throttled SI engine shares: idle control → throttle → manifold → cylinder
    air, and the combustion of the trapped air with the fuel that reaches it (spark timed by the idle
    control), seen by a λ sensor. The manifold loses ``manifold_outflow`` (default: the trapped air)."""
    return {
        "idle.speed_rad_s": speed,
        "throttle.angle_rad": "idle.throttle_angle_rad",
        "throttle.manifold_pressure_pa": "manifold.pressure_pa",
        "throttle.manifold_temperature_k": "manifold.temperature_k",
        "manifold.inflow_kg_s": "throttle.mass_flow_kg_s",
        "manifold.outflow_kg_s": manifold_outflow or trapped_air,
        "air.speed_rad_s": speed,
        "air.manifold_pressure_pa": "manifold.pressure_pa",
        "air.manifold_temperature_k": "manifold.temperature_k",
        "combustion.air_flow_kg_s": trapped_air,
        "combustion.fuel_flow_kg_s": fuel,
        "combustion.speed_rad_s": speed,
        "combustion.manifold_pressure_pa": "manifold.pressure_pa",
        "combustion.spark_retard_rad": "idle.spark_retard_rad",
        "lambda_sensor.lambda_ratio": "combustion.lambda_ratio",
    }


def _port_injection(speed: str, air: str) -> dict[str, str]:
    """Connections of port injection: the ECU times the injectors for the air flow ``air``, and
    the injected fuel passes the wall film."""
    return {
        "ecu.air_flow_kg_s": air,
        "ecu.speed_rad_s": speed,
        "ecu.battery_voltage_v": "injectors.battery_voltage_v",
        "injectors.injection_time_s": "ecu.injection_time_s",
        "injectors.speed_rad_s": speed,
        "film.injected_flow_kg_s": "injectors.injected_flow_kg_s",
    }


def si_engine(egr: bool = False) -> System:
    """Mean-value port-injected SI engine: electronic throttle with idle-speed control, orifice
    throttle, isothermal manifold, speed-density air flow, injectors with x–τ wall film, combustion
    torque, exhaust λ sensor and an ECU with warm-up enrichment, PI λ control, transient fuel
    compensation and fuel cut-off. The ECU is not told the air flow: it measures the manifold
    pressure and temperature and the speed, and estimates the cylinder air with its own
    volumetric-efficiency map (``air_estimate``, Kiencke & Nielsen eq. 3.37), which differs from the
    engine's. On a crankshaft (inputs ``idle.pedal_angle_rad``,
    ``crankshaft.load_torque_nm``, ``injectors.battery_voltage_v``, ``ecu.coolant_temperature_k``). With ``egr`` the
    manifold is adiabatic and also fed by an EGR valve (input ``egr.command_frac``, the ECU's own
    command); the cylinders then burn the fresh-air share of their charge, which the ECU meters for:
    its charge estimate less the EGR flow its own model of the valve gives for its command
    (``ecu_egr``, :class:`~enginelab.components.ecu.EgrAirEstimate`)."""
    speed = SPEED
    fresh_air = "dilution.fresh_air_flow_kg_s" if egr else "air.air_flow_kg_s"
    estimated_air = "ecu_egr.fresh_air_flow_kg_s" if egr else "air_estimate.air_flow_kg_s"
    connections = {
        **_throttled_engine(speed, trapped_air=fresh_air, fuel="film.cylinder_fuel_flow_kg_s",
                            manifold_outflow="air.air_flow_kg_s"),
        **_port_injection(speed, air=estimated_air),
        "air_estimate.speed_rad_s": speed,
        "air_estimate.manifold_pressure_pa": "manifold.pressure_pa",
        "air_estimate.manifold_temperature_k": "manifold.temperature_k",
        "ecu.measured_lambda_ratio": "lambda_sensor.measured_lambda_ratio",
        "ecu.throttle_angle_rad": "idle.pedal_angle_rad",  # the closed-throttle switch: the driver's demand
    }
    parts = [IdleSpeedControl("idle"), Throttle("throttle"), IsothermalManifold("manifold"), CylinderAir("air"),
             MappedCylinderAir("air_estimate"), FuelControl("ecu"), Injectors("injectors"), FuelFilm("film"),
             SparkCombustion("combustion"), LambdaSensor("lambda_sensor")]
    inputs = ["idle.pedal_angle_rad", "injectors.battery_voltage_v", "ecu.coolant_temperature_k"]
    if egr:
        connections["manifold.air_inflow_kg_s"] = connections.pop("manifold.inflow_kg_s")
        connections.update({
            "manifold.egr_inflow_kg_s": "egr.mass_flow_kg_s",
            "manifold.egr_temperature_k": "egr.temperature_k",
            "egr.manifold_pressure_pa": "manifold.pressure_pa",
            "egr.manifold_temperature_k": "manifold.temperature_k",
            "dilution.charge_flow_kg_s": "air.air_flow_kg_s",
            "dilution.egr_frac": "manifold.egr_frac",
            "ecu_egr.command_frac": "egr.command_frac",
            "ecu_egr.manifold_pressure_pa": "manifold.pressure_pa",
            "ecu_egr.manifold_temperature_k": "manifold.temperature_k",
            "ecu_egr.charge_flow_kg_s": "air_estimate.air_flow_kg_s",
        })
        parts = [EgrManifold("manifold") if part.name == "manifold" else part for part in parts]
        parts += [EgrValve("egr"), ChargeDilution("dilution"), EgrAirEstimate("ecu_egr")]
        inputs.append("egr.command_frac")
    return on_shaft(parts, connections, inputs, "si-engine-egr" if egr else "si-engine")


def cng_engine() -> System:
    """Mean-value CNG-converted engine (Arifin et al.): electronic throttle with idle control,
    orifice throttle, isothermal manifold, speed-density air flow, charge backflow, gas injectors fed
    from the regulator, combustion torque, λ sensor and a gas controller with PI λ loop (inputs
    ``idle.pedal_angle_rad`` and ``crankshaft.load_torque_nm``). The controller meters gas for its
    own speed-density estimate of the air (``air_estimate``, Kiencke & Nielsen eq. 3.37 with the
    ECU's volumetric efficiency, from the measured manifold pressure and temperature and the speed),
    not for the air the cylinders take in; the λ loop corrects the estimate's error and the backflow."""
    speed = SPEED
    connections = {
        **_throttled_engine(speed, trapped_air="backflow.trapped_air_kg_s",
                            fuel="gas_injectors.gas_flow_kg_s"),
        "backflow.air_flow_kg_s": "air.air_flow_kg_s",
        "backflow.gas_flow_kg_s": "gas_injectors.gas_flow_kg_s",
        "air_estimate.speed_rad_s": speed,
        "air_estimate.manifold_pressure_pa": "manifold.pressure_pa",
        "air_estimate.manifold_temperature_k": "manifold.temperature_k",
        "ecu.air_flow_kg_s": "air_estimate.air_flow_kg_s",
        "ecu.speed_rad_s": speed,
        "ecu.manifold_pressure_pa": "manifold.pressure_pa",
        "ecu.measured_lambda_ratio": "lambda_sensor.measured_lambda_ratio",
        "gas_injectors.injection_time_s": "ecu.injection_time_s",
        "gas_injectors.speed_rad_s": speed,
        "gas_injectors.manifold_pressure_pa": "manifold.pressure_pa",
    }
    parts = [IdleSpeedControl("idle"), Throttle("throttle"), IsothermalManifold("manifold"), CylinderAir("air"),
             CylinderAir("air_estimate"), Backflow("backflow"), GasControl("ecu"), GasInjectors("gas_injectors"),
             SparkCombustion("combustion"), LambdaSensor("lambda_sensor")]
    return on_shaft(parts, connections, ["idle.pedal_angle_rad"], "cng-engine")


def idle_engine() -> System:
    """Four-state mean-value SI engine for idle-speed work, after Guzzella & Onder: idle-speed
    control (throttle PI and spark), a throttle of linear open area, isothermal manifold, cylinder
    air from a speed map with the residual-gas factor, feed-forward injection for the ECU's own
    speed-density estimate of that air (``air_estimate``, from the manifold pressure and temperature
    and the speed it measures), x–τ wall film, combustion torque and the crankshaft. States: idle
    integral, manifold pressure, film mass, speed. Inputs ``idle.pedal_angle_rad``,
    ``crankshaft.load_torque_nm``, ``injectors.battery_voltage_v``."""
    speed = SPEED
    connections = {
        **_throttled_engine(speed, trapped_air="air.air_flow_kg_s", fuel="film.cylinder_fuel_flow_kg_s"),
        **_port_injection(speed, air="air_estimate.air_flow_kg_s"),
        "air_estimate.speed_rad_s": speed,
        "air_estimate.manifold_pressure_pa": "manifold.pressure_pa",
        "air_estimate.manifold_temperature_k": "manifold.temperature_k",
    }
    del connections["lambda_sensor.lambda_ratio"]  # no λ sensor: feed-forward injection
    parts = [IdleSpeedControl("idle"), LinearThrottle("throttle"), IsothermalManifold("manifold"),
             MappedCylinderAir("air"), MappedCylinderAir("air_estimate"), FeedforwardFuelControl("ecu"),
             Injectors("injectors"), FuelFilm("film"), SparkCombustion("combustion")]
    return on_shaft(parts, connections, ["idle.pedal_angle_rad", "injectors.battery_voltage_v"], "idle-engine")
