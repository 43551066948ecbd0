"""Torque converter with a lock-up clutch (:mod:`enginelab.physics.driveline`)."""

from __future__ import annotations

import jax.numpy as jnp

from ..params import Params, param
from ..physics import driveline
from .base import Component


class TorqueConverterParams(Params):
    # illustrative curves of the shape of Eriksson & Nielsen (2014) Fig. 14.9: stall torque ratio 2.0
    # falling to 1 at the coupling point ν = 0.85; capacity falling to nothing at ν = 1
    ratio_nodes_ratio: tuple = param((0.0, 0.2, 0.4, 0.6, 0.8, 0.85, 0.9, 0.95, 1.0),
                                     doc="speed ratios ν = ω_T/ω_P of the curves", ge=0.0, le=1.0)
    capacity_nm_s2: tuple = param((4.2e-3, 4.2e-3, 4.1e-3, 3.9e-3, 3.3e-3, 3.0e-3, 2.5e-3, 1.5e-3, 0.0),
                                  doc="capacity factor C(ν), T_P = C ω_P² (illustrative)", ge=0.0)
    torque_ratio: tuple = param((2.0, 1.8, 1.6, 1.4, 1.1, 1.0, 1.0, 1.0, 1.0),
                                doc="torque ratio μ(ν) = T_T/T_P (illustrative)", gt=0.0)
    lockup_capacity_nm: float = param(400.0, doc="torque the lock-up clutch carries fully applied", gt=0.0)
    damper_stiffness_nm_rad: float = param(1000.0, doc="torsional damper of the locked clutch: stiffness", gt=0.0)
    damper_damping_nm_s: float = param(8.0, doc="torsional damper of the locked clutch: damping", ge=0.0)


class TorqueConverter(Component):
    """Pump on the engine, turbine on the gearbox input, and a lock-up clutch between them.

    While the clutch slips it carries ``lockup_command_frac`` × its capacity against the slip (whose
    direction is a discrete state, so that the torque is smooth within a step); it locks (a located
    event) when the slip crosses zero with the clutch applied,
    and is then a torsional damper (stiffness and damping on the twist between pump and turbine). It
    unlocks (an event) when the damper's torque exceeds the applied capacity, or when the command is
    released. ``pump_torque_nm`` loads the engine and ``turbine_torque_nm`` drives the gearbox: fluid
    and clutch torque together."""

    Params = TorqueConverterParams
    states = ("twist_rad",)
    discrete_states = ("locked_frac", "slip_direction_ratio")
    inputs = ("pump_speed_rad_s", "turbine_speed_rad_s", "lockup_command_frac")
    outputs = ("pump_torque_nm", "turbine_torque_nm", "clutch_torque_nm", "torque_ratio", "speed_ratio",
               "slip_speed_rad_s", "locked_frac")
    feedthrough = {name: ("pump_speed_rad_s", "turbine_speed_rad_s", "lockup_command_frac")
                   for name in ("pump_torque_nm", "turbine_torque_nm", "clutch_torque_nm", "torque_ratio",
                                "speed_ratio", "slip_speed_rad_s")}
    events = {"lock": "either", "unlock": "falling"}

    def initial_state(self, p):
        return {"twist_rad": 0.0}

    def initial_discrete_state(self, p):
        return {"locked_frac": 0.0, "slip_direction_ratio": 1.0}

    def _clutch_torque_nm(self, x, u, p):
        slip = u["pump_speed_rad_s"] - u["turbine_speed_rad_s"]
        damper = p.damper_stiffness_nm_rad * x["twist_rad"] + p.damper_damping_nm_s * slip
        slipping = x["slip_direction_ratio"] * u["lockup_command_frac"] * p.lockup_capacity_nm
        return jnp.where(x["locked_frac"] > 0.5, damper, slipping)

    def rhs(self, time_s, x, u, p):
        slip = u["pump_speed_rad_s"] - u["turbine_speed_rad_s"]
        return {"twist_rad": jnp.where(x["locked_frac"] > 0.5, slip, 0.0)}

    def output(self, time_s, x, u, p):
        pump, turbine = u["pump_speed_rad_s"], u["turbine_speed_rad_s"]
        fluid_pump, fluid_turbine = driveline.converter_torques_nm(pump, turbine, p.ratio_nodes_ratio,
                                                                   p.capacity_nm_s2, p.torque_ratio)
        clutch = self._clutch_torque_nm(x, u, p)
        return {"pump_torque_nm": fluid_pump + clutch, "turbine_torque_nm": fluid_turbine + clutch,
                "clutch_torque_nm": clutch,
                "torque_ratio": jnp.where(x["locked_frac"] > 0.5, 1.0, driveline.converter_torque_ratio(
                    pump, turbine, p.ratio_nodes_ratio, p.torque_ratio)),
                "speed_ratio": driveline.converter_speed_ratio(pump, turbine), "slip_speed_rad_s": pump - turbine,
                "locked_frac": x["locked_frac"]}

    def event_conditions(self, time_s, x, u, p):
        slip = u["pump_speed_rad_s"] - u["turbine_speed_rad_s"]
        applied = u["lockup_command_frac"] > 0.0
        locked = x["locked_frac"] > 0.5
        capacity = u["lockup_command_frac"] * p.lockup_capacity_nm
        return {"lock": jnp.where(applied & ~locked, slip, 1.0),
                "unlock": jnp.where(locked, capacity - jnp.abs(self._clutch_torque_nm(x, u, p)), 1.0)}

    def on_event(self, name, time_s, x, d, u, p):
        if name == "lock":
            return {"twist_rad": jnp.zeros_like(x["twist_rad"])}, {**d, "locked_frac": jnp.ones_like(d["locked_frac"])}
        direction = jnp.sign(self._clutch_torque_nm({**x, **d}, u, p))  # the slip starts the way the torque pushed
        return x, {"locked_frac": jnp.zeros_like(d["locked_frac"]), "slip_direction_ratio": direction}

    def update(self, time_s, x, d, u, p):
        """A released command opens a locked clutch; a clutch released follows the slip's direction."""
        locked = jnp.where(u["lockup_command_frac"] > 0.0, d["locked_frac"], 0.0)
        slip = u["pump_speed_rad_s"] - u["turbine_speed_rad_s"]
        released = (u["lockup_command_frac"] <= 0.0) & (slip != 0.0)
        return x, {"locked_frac": locked,
                   "slip_direction_ratio": jnp.where(released, jnp.sign(slip), d["slip_direction_ratio"])}
