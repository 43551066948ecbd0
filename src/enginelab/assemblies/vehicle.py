"""Vehicles: driver, powertrain controller, engine on its crankshaft, a torque converter or a dry
clutch, gearbox and body, and the energy audit that watches them, wired by name. The engine is
interchangeable: any engine System whose crankshaft (``crankshaft.speed_rad_s``,
``crankshaft.load_torque_nm``) turns the driveline and whose pedal and torque curves the
controller reads: the mapped engines of :data:`ENGINES`, or a mean-value engine of
:data:`MEAN_VALUE_ENGINES` behind a :class:`~enginelab.components.engine_curves.MeanValueEngineInterface`."""

from __future__ import annotations

from typing import Callable, NamedTuple

from ..components.clutch import FrictionClutch
from ..components.crankshaft import Crankshaft
from ..components.drive_shaft import DriveShaft
from ..components.driver import Driver
from ..components.energy_audit import EnergyAudit
from ..components.engine_curves import MeanValueEngineInterface
from ..components.gearbox import AutomaticGearbox, Gearbox
from ..components.mapped_engine import EfficiencyCurveEngine, FuelMapEngine
from ..components.powertrain_control import AutomatedManualControl, PowertrainControl
from ..components.torque_converter import FluidTorqueConverter, TorqueConverter
from ..components.vehicle_body import SlippingVehicleBody, VehicleBody
from ..core.system import System
from ..errors import ParameterError, unknown_choice
from .diesel import turbo_diesel_parts
from .shaft import SPEED

#: the sample period of the powertrain controller (shift schedule and clutch)
CONTROL_PERIOD_S = 0.01
#: the external inputs of a vehicle: the trace the driver follows and the road's grade
INPUTS = ("driver.target_speed_m_s", "driver.target_acceleration_m_s2", "body.grade_frac")
#: the mapped engines a vehicle can have: fuel from a map over speed and torque, or from an
#: efficiency curve over the share of rated power
ENGINES = {"fuel-map": FuelMapEngine, "efficiency-curve": EfficiencyCurveEngine}


class MeanValueEngine(NamedTuple):
    """A mean-value engine's parts and wiring without their crankshaft (whose torque is
    ``combustion.torque_nm``), the input its pedal sets and the signal of its fuel flow."""

    parts: Callable[[], tuple[list, dict]]
    pedal: str
    fuel_flow: str


#: the mean-value engines a vehicle can have (``engine="mean-value"``), by their engine assembly's
#: name; their parameters come from an engine preset of that assembly
MEAN_VALUE_ENGINES = {"turbo_diesel": MeanValueEngine(turbo_diesel_parts, "fueling.pedal_frac",
                                                      "fueling.fuel_flow_kg_s")}
#: the wiring every vehicle shares
_CONNECTIONS = {
    "driver.speed_m_s": "body.speed_m_s", "driver.road_load_force_n": "body.road_load_force_n",
    "driver.inertial_mass_kg": "body.inertial_mass_kg", "driver.saturated_frac": "pcm.saturated_frac",
    "pcm.wheel_force_demand_n": "driver.wheel_force_demand_n", "pcm.target_speed_m_s": "driver.target_speed_m_s",
    "pcm.speed_m_s": "body.speed_m_s", "pcm.wheel_radius_m": "body.wheel_radius_m",
    "pcm.max_brake_force_n": "body.max_brake_force_n", "pcm.overall_ratio": "gearbox.overall_ratio",
    "pcm.full_load_torque_nm": "engine.full_load_torque_nm", "pcm.motoring_torque_nm": "engine.motoring_torque_nm",
    "engine.pedal_frac": "pcm.pedal_frac", "engine.speed_rad_s": SPEED,
    "crankshaft.engine_torque_nm": "engine.shaft_torque_nm",
    "gearbox.gear_count": "pcm.gear_count", "body.brake_frac": "pcm.brake_frac",
    "audit.fuel_flow_kg_s": "engine.fuel_flow_kg_s", "audit.engine_torque_nm": "engine.torque_nm",
    "audit.shaft_torque_nm": "engine.shaft_torque_nm", "audit.engine_speed_rad_s": SPEED,
    "audit.gearbox_input_speed_rad_s": "gearbox.input_speed_rad_s",
    "audit.wheel_torque_nm": "gearbox.output_torque_nm",
    "audit.drive_speed_rad_s": "body.wheel_speed_rad_s", "audit.road_load_power_w": "body.road_load_power_w",
    "audit.brake_power_w": "body.brake_power_w", "audit.tyre_slip_power_w": "body.tyre_slip_power_w",
    "audit.gearbox_input_kinetic_power_w": "gearbox.input_kinetic_power_w",
}


def _engine(engine: str, mean_value_engine: str) -> tuple[list, dict]:
    """The parts of the named engine, its face to the controller named ``engine``, and their wiring."""
    if engine in ENGINES:
        return [ENGINES[engine]("engine")], {}
    if engine != "mean-value":
        raise ParameterError(unknown_choice("engine", engine, [*ENGINES, "mean-value"]))
    if mean_value_engine not in MEAN_VALUE_ENGINES:
        raise ParameterError(unknown_choice("mean_value_engine", mean_value_engine, list(MEAN_VALUE_ENGINES)))
    chosen = MEAN_VALUE_ENGINES[mean_value_engine]
    parts, connections = chosen.parts()
    return [MeanValueEngineInterface("engine"), *parts], {
        **connections, chosen.pedal: "engine.fuel_pedal_frac", "engine.combustion_torque_nm": "combustion.torque_nm",
        "engine.injected_fuel_flow_kg_s": chosen.fuel_flow}


#: the gearbox's output straight on the wheels, or through an elastic drive shaft (``shaft``)
_RIGID = {"gearbox.output_speed_rad_s": "body.wheel_speed_rad_s", "body.wheel_torque_nm": "gearbox.output_torque_nm",
          "body.reflected_inertia_kg_m2": "gearbox.reflected_inertia_kg_m2",
          "audit.wheel_speed_rad_s": "body.wheel_speed_rad_s", "audit.drive_torque_nm": "gearbox.output_torque_nm"}
_ELASTIC = {"gearbox.output_speed_rad_s": "shaft.speed_rad_s", "shaft.input_torque_nm": "gearbox.output_torque_nm",
            "shaft.input_inertia_kg_m2": "gearbox.reflected_inertia_kg_m2",
            "shaft.wheel_speed_rad_s": "body.wheel_speed_rad_s", "body.wheel_torque_nm": "shaft.torque_nm",
            "body.reflected_inertia_kg_m2": "shaft.reflected_inertia_kg_m2",
            "audit.wheel_speed_rad_s": "shaft.speed_rad_s", "audit.drive_torque_nm": "shaft.torque_nm"}


def _vehicle(name: str, controller, coupling, gearbox, connections: dict, stall: bool, engine: str,
             mean_value_engine: str, tyre_slip: bool, elastic_shaft: bool) -> System:
    engine_parts, engine_connections = _engine(engine, mean_value_engine)
    body = SlippingVehicleBody("body") if tyre_slip else VehicleBody("body")
    shaft = [DriveShaft("shaft")] if elastic_shaft else []
    parts = [Driver("driver"), controller, *engine_parts, Crankshaft("crankshaft", stall=stall), coupling,
             gearbox, *shaft, body, EnergyAudit("audit")]
    return System(parts, connections={**_CONNECTIONS, **(_ELASTIC if elastic_shaft else _RIGID), **engine_connections,
                                      **connections}, inputs=INPUTS, name=name)


def automatic_vehicle(stall: bool = True, engine: str = "fuel-map", mean_value_engine: str = "turbo_diesel",
                      tyre_slip: bool = False, elastic_shaft: bool = False, converter_fluid: bool = False) -> System:
    """An engine (mapped, of :data:`ENGINES`, or ``"mean-value"``, the one of
    :data:`MEAN_VALUE_ENGINES` named by ``mean_value_engine``) with a torque converter (lock-up
    clutch) and an automatic gearbox that shifts in a torque and an inertia phase; with
    ``tyre_slip``, driven wheels that slip
    (:class:`~enginelab.components.vehicle_body.SlippingVehicleBody`) instead of rolling; with
    ``elastic_shaft``, an elastic drive shaft (:class:`~enginelab.components.drive_shaft.DriveShaft`)
    between the gearbox and the wheels; with ``converter_fluid``, a converter whose circulation flow
    takes time (:class:`~enginelab.components.torque_converter.FluidTorqueConverter`)."""
    converter = FluidTorqueConverter("converter") if converter_fluid else TorqueConverter("converter")
    controller = PowertrainControl("pcm", sample_period_s=CONTROL_PERIOD_S)
    return _vehicle("automatic-vehicle", controller, converter, AutomaticGearbox("gearbox"), {
                        "pcm.torque_ratio": "converter.torque_ratio",
                        "crankshaft.load_torque_nm": "converter.pump_torque_nm",
                        "converter.pump_speed_rad_s": SPEED,
                        "converter.turbine_speed_rad_s": "gearbox.input_speed_rad_s",
                        "converter.lockup_command_frac": "pcm.clutch_command_frac",
                        "gearbox.input_torque_nm": "converter.turbine_torque_nm",
                        "audit.coupling_input_torque_nm": "converter.pump_torque_nm",
                        "audit.coupling_output_torque_nm": "converter.turbine_torque_nm"},
                    stall, engine, mean_value_engine, tyre_slip, elastic_shaft)


def automated_manual_vehicle(stall: bool = True, engine: str = "fuel-map", mean_value_engine: str = "turbo_diesel",
                             tyre_slip: bool = False, elastic_shaft: bool = False) -> System:
    """An engine, wheels and drive shaft (as :func:`automatic_vehicle`'s) with a dry clutch and an
    automated manual gearbox."""
    return _vehicle("automated-manual-vehicle", AutomatedManualControl("pcm", sample_period_s=CONTROL_PERIOD_S),
                    FrictionClutch("clutch"), Gearbox("gearbox"), {
                        "pcm.clutch_capacity_nm": "clutch.capacity_nm",
                        "crankshaft.load_torque_nm": "clutch.torque_nm",
                        "clutch.input_speed_rad_s": SPEED, "clutch.output_speed_rad_s": "gearbox.input_speed_rad_s",
                        "clutch.command_frac": "pcm.clutch_command_frac",
                        "gearbox.input_torque_nm": "clutch.torque_nm",
                        "audit.coupling_input_torque_nm": "clutch.torque_nm",
                        "audit.coupling_output_torque_nm": "clutch.torque_nm"},
                    stall, engine, mean_value_engine, tyre_slip, elastic_shaft)


def engine_kind(system: System) -> str:
    """The kind of a vehicle's engine: a key of :data:`ENGINES`, or ``mean-value``."""
    engine = system.components["engine"]
    return "mean-value" if isinstance(engine, MeanValueEngineInterface) else next(
        kind for kind, kind_class in ENGINES.items() if type(engine) is kind_class)


def vehicle_coupling(system: System) -> str:
    """The name of the part between a vehicle's engine and its gearbox: ``converter`` or ``clutch``."""
    return "converter" if "converter" in system.components else "clutch"
