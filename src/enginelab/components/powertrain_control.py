"""Powertrain controller: the wheel force demand made into pedal and brake, the gear and the
lock-up clutch (the engine's and the transmission's control units together)."""

from __future__ import annotations

import jax.numpy as jnp

from ..params import Params, param
from ..physics import engine_map, shifting
from .base import Component


class PowertrainControlParams(Params):
    upshift_light_m_s: tuple = param((4.0, 7.5, 11.0, 14.5, 18.0),
                                     doc="speed of each upshift (1-2, 2-3, …) with the pedal barely down "
                                     "(illustrative)", gt=0.0)
    upshift_full_m_s: tuple = param((9.0, 16.0, 24.0, 32.0, 40.0),
                                    doc="speed of each upshift with the pedal fully down (illustrative)", gt=0.0)
    hysteresis_m_s: float = param(2.0, doc="a downshift comes this far below the upshift", ge=0.0)
    gear_time_s: float = param(2.0, doc="least time in a gear before the next shift", ge=0.0)
    lockup_gear_count: float = param(2.0, doc="lowest gear in which the lock-up clutch is applied", ge=1.0)
    lockup_speed_m_s: float = param(5.0, doc="speed above which the lock-up clutch is applied", ge=0.0)
    shift_time_s: float = param(0.5, doc="time after a shift before the lock-up clutch is applied again", ge=0.0)
    lockup_apply_time_s: float = param(0.5, doc="time in which the lock-up clutch's pressure rises to full", gt=0.0)
    stop_speed_m_s: float = param(0.1, doc="trace speed below which the controller holds the brakes on", gt=0.0)
    initial_gear_count: float = param(1.0, doc="gear at t = 0", ge=1.0)


class PowertrainControl(Component):
    """The demand F_wheel becomes an engine torque T = F r / (i η μ) (i the overall ratio, η the
    gearbox's efficiency, μ the converter's torque ratio), asked of the engine by its pedal; what
    the engine cannot take back at its motoring torque goes to the brakes. Each sample, the shift
    schedule (:mod:`enginelab.physics.shifting`) picks the gear, no sooner than ``gear_time_s`` after
    the last shift, and the lock-up clutch is applied
    in the gears and speeds of the schedule, its pressure rising over ``lockup_apply_time_s``, and
    released during a shift. ``sample_period_s`` is the period of its task (default 10 ms)."""

    Params = PowertrainControlParams

    def __init__(self, name: str, sample_period_s: float = 0.01):
        super().__init__(name, sample_period_s)
    discrete_states = ("gear_count", "since_shift_s", "lockup_command_frac")
    inputs = ("wheel_force_demand_n", "target_speed_m_s", "speed_m_s", "wheel_radius_m", "max_brake_force_n",
              "overall_ratio", "torque_ratio", "full_load_torque_nm", "motoring_torque_nm")
    outputs = ("pedal_frac", "brake_frac", "gear_count", "lockup_command_frac", "saturated_frac")
    feedthrough = {name: ("wheel_force_demand_n", "target_speed_m_s", "wheel_radius_m", "max_brake_force_n",
                          "overall_ratio", "torque_ratio", "full_load_torque_nm", "motoring_torque_nm")
                   for name in ("pedal_frac", "brake_frac", "saturated_frac")}

    def initial_discrete_state(self, p):
        return {"gear_count": p.initial_gear_count, "since_shift_s": p.gear_time_s, "lockup_command_frac": 0.0}

    def _commands(self, u, p):
        multiplication = u["overall_ratio"] * u["torque_ratio"] / u["wheel_radius_m"]  # wheel force per N·m
        demand = u["wheel_force_demand_n"] / multiplication
        pedal = engine_map.pedal_for_torque_frac(demand, u["full_load_torque_nm"], u["motoring_torque_nm"])
        stopping = u["target_speed_m_s"] < p.stop_speed_m_s
        brake = jnp.clip((u["motoring_torque_nm"] - demand) * multiplication / u["max_brake_force_n"], 0.0, 1.0)
        return {"pedal_frac": jnp.where(stopping, 0.0, pedal), "brake_frac": jnp.where(stopping, 1.0, brake),
                "saturated_frac": jnp.where(demand > u["full_load_torque_nm"], 1.0, 0.0)}

    def output(self, time_s, x, u, p):
        c = self._commands(u, p)
        return {"pedal_frac": c["pedal_frac"], "brake_frac": c["brake_frac"],
                "gear_count": x["gear_count"], "lockup_command_frac": x["lockup_command_frac"],
                "saturated_frac": c["saturated_frac"]}

    def update(self, time_s, x, d, u, p):
        pedal = self._commands(u, p)["pedal_frac"]
        scheduled = shifting.scheduled_gear_count(d["gear_count"], u["speed_m_s"], pedal, p.upshift_light_m_s,
                                                  p.upshift_full_m_s, p.hysteresis_m_s)
        gear = jnp.where(d["since_shift_s"] >= p.gear_time_s, scheduled, d["gear_count"])
        since = jnp.where(gear != d["gear_count"], 0.0, d["since_shift_s"] + self.sample_period_s)
        applied = (gear >= p.lockup_gear_count) & (u["speed_m_s"] > p.lockup_speed_m_s) & (since >= p.shift_time_s)
        rising = jnp.minimum(d["lockup_command_frac"] + self.sample_period_s / p.lockup_apply_time_s, 1.0)
        return x, {"gear_count": gear, "since_shift_s": since,
                   "lockup_command_frac": jnp.where(applied, rising, 0.0)}
