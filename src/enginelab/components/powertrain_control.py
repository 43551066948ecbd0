"""Powertrain controllers: the wheel force demand made into pedal and brake, the gear and the
clutch (the engine's and the transmission's control units together), for an automatic gearbox
with a torque converter (:class:`PowertrainControl`) and for an automated manual gearbox with a
dry clutch (:class:`AutomatedManualControl`)."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import engine_map, shifting
from ..units import rpm_to_rad_s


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
    shift_time_s: float = param(0.5, doc="time after a shift before the clutch is applied again", ge=0.0)
    clutch_apply_time_s: float = param(0.5, doc="time in which the clutch's pressure rises to full", gt=0.0)
    stop_speed_m_s: float = param(0.1, doc="trace speed below which the controller holds the brakes on", gt=0.0)
    initial_gear_count: float = param(1.0, doc="gear at t = 0", ge=1.0)


class PowertrainControl(Component):
    """The demand F_wheel becomes an engine torque T = F r / (i η μ) (i the overall ratio, η the
    gearbox's efficiency, μ the converter's torque ratio), asked of the engine by its pedal; what
    the engine cannot take back at its motoring torque goes to the brakes. Each sample, the shift
    schedule (:mod:`enginelab.physics.shifting`) picks the gear, no sooner than ``gear_time_s`` after
    the last shift, and the lock-up clutch is applied in the gears and speeds of the schedule, its
    pressure rising over ``clutch_apply_time_s``, and released during a shift. ``sample_period_s``
    is the period of its task (default 10 ms)."""

    Params = PowertrainControlParams

    def __init__(self, name: str, sample_period_s: float = 0.01):
        super().__init__(name, sample_period_s)
    discrete_states = ("gear_count", "since_shift_s", "clutch_command_frac")
    inputs = ("wheel_force_demand_n", "target_speed_m_s", "speed_m_s", "wheel_radius_m", "max_brake_force_n",
              "overall_ratio", "torque_ratio", "full_load_torque_nm", "motoring_torque_nm")
    outputs = ("pedal_frac", "brake_frac", "gear_count", "clutch_command_frac", "saturated_frac")
    feedthrough = {name: ("wheel_force_demand_n", "target_speed_m_s", "wheel_radius_m", "max_brake_force_n",
                          "overall_ratio", "torque_ratio", "full_load_torque_nm", "motoring_torque_nm")
                   for name in ("pedal_frac", "brake_frac", "saturated_frac")}

    def initial_discrete_state(self, p):
        return {"gear_count": p.initial_gear_count, "since_shift_s": p.gear_time_s, "clutch_command_frac": 0.0}

    def _torque_ratio(self, u):
        return u["torque_ratio"]

    def _overrun_torque_nm(self, u, p):
        """The engine torque below which the brakes take over."""
        return u["motoring_torque_nm"]

    def _commands(self, x, u, p):
        multiplication = u["overall_ratio"] * self._torque_ratio(u) / u["wheel_radius_m"]  # wheel force per N·m
        demand = u["wheel_force_demand_n"] / multiplication
        pedal = engine_map.pedal_for_torque_frac(demand, u["full_load_torque_nm"], u["motoring_torque_nm"])
        stopping = u["target_speed_m_s"] < p.stop_speed_m_s
        brake = jnp.clip((self._overrun_torque_nm(u, p) - demand) * multiplication / u["max_brake_force_n"], 0.0, 1.0)
        return {"pedal_frac": jnp.where(stopping, 0.0, pedal), "brake_frac": jnp.where(stopping, 1.0, brake),
                "saturated_frac": jnp.where(demand > u["full_load_torque_nm"], 1.0, 0.0), "demand_nm": demand,
                "stopping": stopping}

    def output(self, time_s, x, u, p):
        c = self._commands(x, u, p)
        return {"pedal_frac": c["pedal_frac"], "brake_frac": c["brake_frac"],
                "gear_count": x["gear_count"], "clutch_command_frac": x["clutch_command_frac"],
                "saturated_frac": c["saturated_frac"]}

    def _clutch_command_frac(self, d, u, p, gear, since, commands):
        """The lock-up clutch: applied in the schedule's gears and speeds once a shift is over."""
        applied = (gear >= p.lockup_gear_count) & (u["speed_m_s"] > p.lockup_speed_m_s) & (since >= p.shift_time_s)
        return jnp.where(applied, self._rising(d, p), 0.0)

    def _rising(self, d, p):
        return jnp.minimum(d["clutch_command_frac"] + self.sample_period_s / p.clutch_apply_time_s, 1.0)

    def update(self, time_s, x, d, u, p):
        commands = self._commands({**x, **d}, u, p)
        scheduled = shifting.scheduled_gear_count(d["gear_count"], u["speed_m_s"], commands["pedal_frac"],
                                                  p.upshift_light_m_s, p.upshift_full_m_s, p.hysteresis_m_s)
        gear = jnp.where(d["since_shift_s"] >= p.gear_time_s, scheduled, d["gear_count"])
        since = jnp.where(gear != d["gear_count"], 0.0, d["since_shift_s"] + self.sample_period_s)
        return x, {"gear_count": gear, "since_shift_s": since,
                   "clutch_command_frac": self._clutch_command_frac(d, u, p, gear, since, commands)}


class AutomatedManualControlParams(PowertrainControlParams):
    launch_speed_rad_s: float = param(rpm_to_rad_s(750.0), doc="gearbox input speed below which the clutch "
                                      "slips, carrying the torque asked for, while the engine idles", gt=0.0)
    launch_torque_frac: float = param(0.8, doc="largest share of the engine's full-load torque the slipping clutch "
                                      "carries at launch (the rest holds the engine's speed)", gt=0.0, le=1.0)
    sailing_frac: float = param(0.0, doc="1: the clutch opens whenever the wheels ask for no drive and the engine "
                                "idles (sailing, as FASTSim's conventional vehicle, whose engine never takes "
                                "power back); 0: engine braking", ge=0.0, le=1.0)


class AutomatedManualControl(PowertrainControl):
    """The controller of an automated manual gearbox with a dry clutch (no converter, μ = 1). The
    clutch is open while the vehicle stops, during ``shift_time_s`` after each shift (the torque
    interruption; the pedal is released while the clutch is open) and, with sailing, whenever the
    wheels ask for no drive. Below the launch speed it slips, carrying the torque asked for up to
    a share of the engine's full-load torque (``clutch_capacity_nm`` is the clutch's), its pressure
    rising no faster than over ``clutch_apply_time_s``; above it its pressure rises to full over
    ``clutch_apply_time_s``, and the engine's speed is pulled to the gearbox's (the inertia phase)."""

    Params = AutomatedManualControlParams
    inputs = ("wheel_force_demand_n", "target_speed_m_s", "speed_m_s", "wheel_radius_m", "max_brake_force_n",
              "overall_ratio", "full_load_torque_nm", "motoring_torque_nm", "clutch_capacity_nm")
    feedthrough = {name: ("wheel_force_demand_n", "target_speed_m_s", "wheel_radius_m", "max_brake_force_n",
                          "overall_ratio", "full_load_torque_nm", "motoring_torque_nm")
                   for name in ("pedal_frac", "brake_frac", "saturated_frac")}

    def _torque_ratio(self, u):
        return 1.0

    def _overrun_torque_nm(self, u, p):
        return jnp.where(p.sailing_frac > 0.5, 0.0, u["motoring_torque_nm"])

    def _commands(self, x, u, p):
        commands = super()._commands(x, u, p)
        open_clutch = x["clutch_command_frac"] <= 0.0
        return {**commands, "pedal_frac": jnp.where(open_clutch, 0.0, commands["pedal_frac"])}

    def _clutch_command_frac(self, d, u, p, gear, since, commands):
        demand = commands["demand_nm"]
        open_clutch = commands["stopping"] | (since < p.shift_time_s) | ((p.sailing_frac > 0.5) & (demand <= 0.0))
        input_speed = u["speed_m_s"] * u["overall_ratio"] / u["wheel_radius_m"]
        carried = jnp.clip(demand, 0.0, p.launch_torque_frac * u["full_load_torque_nm"])
        launching = jnp.minimum(carried / u["clutch_capacity_nm"], self._rising(d, p))
        return jnp.where(open_clutch, 0.0, jnp.where(input_speed < p.launch_speed_rad_s, launching,
                                                     self._rising(d, p)))
