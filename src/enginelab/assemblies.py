"""Engines assembled from components: the Systems behind the presets.

Each function returns a :class:`~enginelab.system.System` with its components wired by name; the
shipped parameter sets that go with them are in :mod:`enginelab.presets`.
"""

from __future__ import annotations

from .components import crossley_cook as cc
from .components.crankshaft import Crankshaft
from .components.cylinders import CoupledCombustion, CylinderAir, MappedCylinderAir, SparkCombustion
from .components.dynamometer import Dynamometer
from .components.ecu import FeedforwardFuelControl, FuelControl, GasControl, IdleSpeedControl
from .components.egr import ChargeDilution, EgrValve
from .components.fuel import FuelFilm, Injectors, LambdaSensor
from .components.gas import Backflow, GasInjectors
from .components.manifold import ChargeAirManifold, EgrManifold, IsothermalManifold
from .components.throttle import LinearThrottle, Throttle
from .components.turbocharger import Compressor, DieselFueling, ExhaustManifold, Intercooler, Turbine, TurboShaft
from .errors import WiringError
from .system import System


def crossley_cook_engine() -> System:
    """Crossley & Cook's (1991) throttle-to-crankshaft SI engine (published coefficients).

    External inputs: ``throttle.angle_rad`` and ``crankshaft.load_torque_nm``.
    """
    return System(
        [cc.Throttle("throttle"), cc.Manifold("manifold"), cc.PortFlow("ports"), cc.Induction("induction"),
         cc.Torque("torque"), Crankshaft("crankshaft")],
        connections={
            "throttle.manifold_pressure_pa": "manifold.pressure_pa",
            "manifold.inflow_kg_s": "throttle.mass_flow_kg_s",
            "manifold.outflow_kg_s": "ports.mass_flow_kg_s",
            "ports.speed_rad_s": "crankshaft.speed_rad_s",
            "ports.manifold_pressure_pa": "manifold.pressure_pa",
            "induction.speed_rad_s": "crankshaft.speed_rad_s",
            "induction.mass_flow_kg_s": "ports.mass_flow_kg_s",
            "torque.charge_kg": "induction.charge_kg",
            "torque.speed_rad_s": "crankshaft.speed_rad_s",
            "torque.air_flow_kg_s": "ports.mass_flow_kg_s",
            "crankshaft.engine_torque_nm": "torque.torque_nm",
        },
        inputs=["throttle.angle_rad", "crankshaft.load_torque_nm"],
        name="crossley-cook")


SPEED = "crankshaft.speed_rad_s"  # the engine speed, which every engine's parts read


def _on_shaft(parts, connections, inputs, name: str) -> System:
    """Finish an engine on its crankshaft, driven by ``combustion.torque_nm`` against the input
    ``crankshaft.load_torque_nm``."""
    return System([*parts, Crankshaft("crankshaft")], connections={**connections,
                                                                   "crankshaft.engine_torque_nm": "combustion.torque_nm"},
                  inputs=[*inputs, "crankshaft.load_torque_nm"], name=name)


def on_dynamometer(system: System) -> System:
    """The engine of ``system`` on a test bench: its crankshaft and load replaced by a dynamometer
    that imposes the input ``dynamometer.set_speed_rad_s``, which every part that read the
    crankshaft's speed now reads."""
    shaft_signals = {source for source in system.connections.values() if source.startswith("crankshaft.")}
    if "crankshaft" not in system.components or shaft_signals - {SPEED}:
        raise WiringError(f"{system.name} has no crankshaft whose speed alone its parts read, to put on a "
                          f"dynamometer (it reads {', '.join(sorted(shaft_signals)) or 'nothing of a crankshaft'})")
    parts = [c for c in system.components.values() if c.name != "crankshaft"] + [Dynamometer("dynamometer")]
    connections = {target: "dynamometer.speed_rad_s" if source == SPEED else source
                   for target, source in system.connections.items() if not target.startswith("crankshaft.")}
    inputs = [*(i for i in system.inputs if not i.startswith("crankshaft.")), "dynamometer.set_speed_rad_s"]
    return System(parts, connections=connections, inputs=inputs, name=f"{system.name}-on-dynamometer")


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
    manifold is adiabatic and also fed by an EGR valve (input ``egr.command_frac``); the cylinders
    then burn the fresh-air share of their charge, which the ECU meters for (its estimate diluted
    by the manifold's EGR fraction: the ECU is assumed to know it, from a model of its valve)."""
    speed = SPEED
    fresh_air = "dilution.fresh_air_flow_kg_s" if egr else "air.air_flow_kg_s"
    estimated_air = "ecu_dilution.fresh_air_flow_kg_s" if egr else "air_estimate.air_flow_kg_s"
    connections = {
        **_throttled_engine(speed, trapped_air=fresh_air, fuel="film.cylinder_fuel_flow_kg_s",
                            manifold_outflow="air.air_flow_kg_s"),
        **_port_injection(speed, air=estimated_air),
        "air_estimate.speed_rad_s": speed,
        "air_estimate.manifold_pressure_pa": "manifold.pressure_pa",
        "air_estimate.manifold_temperature_k": "manifold.temperature_k",
        "ecu.measured_lambda_ratio": "lambda_sensor.measured_lambda_ratio",
        "ecu.throttle_angle_rad": "idle.throttle_angle_rad",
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
            "ecu_dilution.charge_flow_kg_s": "air_estimate.air_flow_kg_s",
            "ecu_dilution.egr_frac": "manifold.egr_frac",
        })
        parts = [EgrManifold("manifold") if part.name == "manifold" else part for part in parts]
        parts += [EgrValve("egr"), ChargeDilution("dilution"), ChargeDilution("ecu_dilution")]
        inputs.append("egr.command_frac")
    return _on_shaft(parts, connections, inputs, "si-engine-egr" if egr else "si-engine")


def cng_engine() -> System:
    """Mean-value CNG-converted engine (Arifin et al.): electronic throttle with idle control,
    orifice throttle, isothermal manifold, speed-density air flow, charge backflow, gas injectors fed
    from the regulator, combustion torque, λ sensor and a gas controller with PI λ loop (inputs
    ``idle.pedal_angle_rad`` and ``crankshaft.load_torque_nm``)."""
    speed = SPEED
    connections = {
        **_throttled_engine(speed, trapped_air="backflow.trapped_air_kg_s",
                            fuel="gas_injectors.gas_flow_kg_s"),
        "backflow.air_flow_kg_s": "air.air_flow_kg_s",
        "backflow.gas_flow_kg_s": "gas_injectors.gas_flow_kg_s",
        "ecu.air_flow_kg_s": "air.air_flow_kg_s",
        "ecu.speed_rad_s": speed,
        "ecu.manifold_pressure_pa": "manifold.pressure_pa",
        "ecu.measured_lambda_ratio": "lambda_sensor.measured_lambda_ratio",
        "gas_injectors.injection_time_s": "ecu.injection_time_s",
        "gas_injectors.speed_rad_s": speed,
        "gas_injectors.manifold_pressure_pa": "manifold.pressure_pa",
    }
    parts = [IdleSpeedControl("idle"), Throttle("throttle"), IsothermalManifold("manifold"), CylinderAir("air"),
             Backflow("backflow"), GasControl("ecu"), GasInjectors("gas_injectors"), SparkCombustion("combustion"),
             LambdaSensor("lambda_sensor")]
    return _on_shaft(parts, connections, ["idle.pedal_angle_rad"], "cng-engine")


def idle_engine() -> System:
    """Four-state mean-value SI engine for idle-speed work, after Guzzella & Onder: idle-speed
    control (throttle PI and spark), a throttle of linear open area, isothermal manifold, cylinder
    air from a speed map with the residual-gas factor, feed-forward injection, x–τ wall film,
    combustion torque and the crankshaft. States: idle integral, manifold pressure, film mass,
    speed. Inputs ``idle.pedal_angle_rad``, ``crankshaft.load_torque_nm``,
    ``injectors.battery_voltage_v``."""
    speed = SPEED
    connections = {
        **_throttled_engine(speed, trapped_air="air.air_flow_kg_s", fuel="film.cylinder_fuel_flow_kg_s"),
        **_port_injection(speed, air="air.air_flow_kg_s"),
    }
    del connections["lambda_sensor.lambda_ratio"]  # no λ sensor: feed-forward injection
    parts = [IdleSpeedControl("idle"), LinearThrottle("throttle"), IsothermalManifold("manifold"),
             MappedCylinderAir("air"), FeedforwardFuelControl("ecu"), Injectors("injectors"), FuelFilm("film"),
             SparkCombustion("combustion")]
    return _on_shaft(parts, connections, ["idle.pedal_angle_rad", "injectors.battery_voltage_v"], "idle-engine")


def turbo_diesel() -> System:
    """Mean-value turbocharged diesel: pedal-commanded fuel with smoke limiter, compressor,
    intercooler, adiabatic intake manifold, speed-density air flow, combustion torque, exhaust
    manifold, turbine with wastegate and turbo shaft, on a crankshaft (inputs ``fueling.pedal_frac``,
    ``crankshaft.load_torque_nm``)."""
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
    inputs = ["fueling.pedal_frac"]
    return _on_shaft(parts, connections, inputs, "turbo-diesel")
