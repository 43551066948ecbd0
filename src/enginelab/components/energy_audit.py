"""Energy audit of a vehicle: the work that crosses each part of the powertrain, integrated with
the vehicle's own states (:mod:`enginelab.analysis.drives` turns it into the audit's table)."""

from __future__ import annotations

from ..core.component import Component
from ..params import Params, param
from ..physics.fuels import fuel

GASOLINE = fuel("gasoline")  # the defaults' fuel


class EnergyAuditParams(Params):
    lower_heating_value_j_kg: float = param(GASOLINE.lower_heating_value_j_kg, doc="lower heating value of the fuel",
                                            gt=0.0)


class EnergyAudit(Component):
    """dE/dt of each crossing, from the signals of the parts it watches: the fuel's energy ṁ_f H_u,
    the engine's brake work T ω and the accessories' share (T - T_shaft) ω, the work into and out
    of the coupling (converter or clutch: T_in ω_engine, T_out ω_gearbox), the work that speeds up
    the gearbox's input while it turns free in a shift, the gearbox's output work T_w ω_w, the
    work the vehicle's body gets at its wheels (less than that by the losses of an elastic drive
    shaft between them), and the powers the body loses to the road load, the brakes and the tyres'
    slip. Integrated by the run's own method, the balances close to its accuracy; what does not
    close is the model's own energy error."""

    Params = EnergyAuditParams
    states = ("fuel_energy_j", "brake_work_j", "accessory_work_j", "coupling_input_work_j", "coupling_output_work_j",
              "wheel_work_j", "drive_work_j", "road_load_work_j", "braking_work_j", "tyre_slip_work_j",
              "gearbox_input_kinetic_j")
    inputs = ("fuel_flow_kg_s", "engine_torque_nm", "shaft_torque_nm", "engine_speed_rad_s",
              "coupling_input_torque_nm", "coupling_output_torque_nm", "gearbox_input_speed_rad_s",
              "wheel_torque_nm", "wheel_speed_rad_s", "drive_torque_nm", "drive_speed_rad_s",
              "road_load_power_w", "brake_power_w", "tyre_slip_power_w", "gearbox_input_kinetic_power_w")
    outputs = ()
    feedthrough = False

    def initial_state(self, p):
        return {name: 0.0 for name in self.states}

    def rhs(self, time_s, x, u, p):
        engine = u["engine_speed_rad_s"]
        return {"fuel_energy_j": u["fuel_flow_kg_s"] * p.lower_heating_value_j_kg,
                "brake_work_j": u["engine_torque_nm"] * engine,
                "accessory_work_j": (u["engine_torque_nm"] - u["shaft_torque_nm"]) * engine,
                "coupling_input_work_j": u["coupling_input_torque_nm"] * engine,
                "coupling_output_work_j": u["coupling_output_torque_nm"] * u["gearbox_input_speed_rad_s"],
                "wheel_work_j": u["wheel_torque_nm"] * u["wheel_speed_rad_s"],
                "drive_work_j": u["drive_torque_nm"] * u["drive_speed_rad_s"],
                "road_load_work_j": u["road_load_power_w"], "braking_work_j": u["brake_power_w"],
                "tyre_slip_work_j": u["tyre_slip_power_w"],
                "gearbox_input_kinetic_j": u["gearbox_input_kinetic_power_w"]}

    def output(self, time_s, x, u, p):
        return {}
