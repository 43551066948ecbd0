"""A vehicle: driver, powertrain controller, engine on its crankshaft, torque converter, gearbox and
body, wired by name. The engine is interchangeable: any engine System whose crankshaft
(``crankshaft.speed_rad_s``, ``crankshaft.load_torque_nm``) turns the converter and whose pedal and
torque curves the controller reads."""

from __future__ import annotations

from ..components.crankshaft import Crankshaft
from ..components.driver import Driver
from ..components.gearbox import Gearbox
from ..components.mapped_engine import FuelMapEngine
from ..components.powertrain_control import PowertrainControl
from ..components.torque_converter import TorqueConverter
from ..components.vehicle_body import VehicleBody
from ..system import System
from .shaft import SPEED

#: the sample period of the powertrain controller (shift schedule and lock-up)
CONTROL_PERIOD_S = 0.01
#: the external inputs of a vehicle: the trace the driver follows and the road's grade
INPUTS = ("driver.target_speed_m_s", "driver.target_acceleration_m_s2", "body.grade_frac")


def automatic_vehicle(stall: bool = True) -> System:
    """A map-based engine with a torque converter and an automatic gearbox (see the module docstring)."""
    parts = [Driver("driver"), PowertrainControl("pcm", sample_period_s=CONTROL_PERIOD_S), FuelMapEngine("engine"),
             Crankshaft("crankshaft", stall=stall), TorqueConverter("converter"), Gearbox("gearbox"),
             VehicleBody("body")]
    connections = {
        "driver.speed_m_s": "body.speed_m_s", "driver.road_load_force_n": "body.road_load_force_n",
        "driver.inertial_mass_kg": "body.inertial_mass_kg", "driver.saturated_frac": "pcm.saturated_frac",
        "pcm.wheel_force_demand_n": "driver.wheel_force_demand_n", "pcm.target_speed_m_s": "driver.target_speed_m_s",
        "pcm.speed_m_s": "body.speed_m_s", "pcm.wheel_radius_m": "body.wheel_radius_m",
        "pcm.max_brake_force_n": "body.max_brake_force_n", "pcm.overall_ratio": "gearbox.overall_ratio",
        "pcm.torque_ratio": "converter.torque_ratio", "pcm.full_load_torque_nm": "engine.full_load_torque_nm",
        "pcm.motoring_torque_nm": "engine.motoring_torque_nm",
        "engine.pedal_frac": "pcm.pedal_frac", "engine.speed_rad_s": SPEED,
        "crankshaft.engine_torque_nm": "engine.shaft_torque_nm",
        "crankshaft.load_torque_nm": "converter.pump_torque_nm",
        "converter.pump_speed_rad_s": SPEED, "converter.turbine_speed_rad_s": "gearbox.input_speed_rad_s",
        "converter.lockup_command_frac": "pcm.lockup_command_frac",
        "gearbox.gear_count": "pcm.gear_count", "gearbox.output_speed_rad_s": "body.wheel_speed_rad_s",
        "gearbox.input_torque_nm": "converter.turbine_torque_nm",
        "body.wheel_torque_nm": "gearbox.output_torque_nm", "body.brake_frac": "pcm.brake_frac",
        "body.reflected_inertia_kg_m2": "gearbox.reflected_inertia_kg_m2",
    }
    return System(parts, connections=connections, inputs=INPUTS, name="automatic-vehicle")
