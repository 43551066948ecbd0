"""Gearbox with its final drive (Luo et al. eq. 5-6, :mod:`enginelab.physics.driveline`)."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import driveline


class GearboxParams(Params):
    gear_ratio: tuple = param((4.15, 2.37, 1.56, 1.16, 0.86, 0.69),
                              doc="ratio of each gear, first to last (illustrative six-speed automatic)", gt=0.0)
    final_drive_ratio: float = param(3.5, doc="ratio of the final drive", gt=0.0)
    efficiency_frac: float = param(0.93, doc="efficiency of gearbox and final drive together", gt=0.0, le=1.0)
    input_inertia_kg_m2: float = param(0.06, doc="inertia on the input shaft (turbine and gear set)", ge=0.0)


class Gearbox(Component):
    """The gear (an input, from the transmission's controller) sets the ratio i = i_g i_fd. The
    input turns at N_i = i N_o (eq. 6); the output carries i (T_i - J dN_i/dt) with the efficiency
    on the power's direction (eq. 5), the input inertia's share J i² being handed to the vehicle
    as ``reflected_inertia_kg_m2`` at the wheels. ``input_kinetic_energy_j`` and
    ``input_kinetic_power_w`` are the kinetic energy of an input shaft turning free of the output
    and the power that speeds it up (none here: it never does)."""

    Params = GearboxParams
    inputs = ("gear_count", "output_speed_rad_s", "input_torque_nm")
    outputs = ("input_speed_rad_s", "output_torque_nm", "overall_ratio", "reflected_inertia_kg_m2",
               "input_kinetic_energy_j", "input_kinetic_power_w")
    feedthrough = {"input_speed_rad_s": ("gear_count", "output_speed_rad_s"),
                   "output_torque_nm": ("gear_count", "input_torque_nm"),
                   "overall_ratio": ("gear_count",), "reflected_inertia_kg_m2": ("gear_count",)}

    @staticmethod
    def overall_ratio(gear_count, p):
        """i = i_g i_fd of the engaged gear (1 … n, held in that range)."""
        ratio = p.gear_ratio[0]
        for gear, value in enumerate(p.gear_ratio[1:], start=2):
            ratio = jnp.where(gear_count >= gear, value, ratio)
        return ratio * p.final_drive_ratio

    def output(self, time_s, x, u, p):
        ratio = self.overall_ratio(u["gear_count"], p)
        return {"input_speed_rad_s": driveline.gearbox_input_speed_rad_s(u["output_speed_rad_s"], ratio),
                "output_torque_nm": driveline.gearbox_output_torque_nm(u["input_torque_nm"], 0.0, ratio,
                                                                       p.efficiency_frac, 0.0),
                "overall_ratio": ratio, "reflected_inertia_kg_m2": p.input_inertia_kg_m2 * ratio ** 2,
                "input_kinetic_energy_j": 0.0 * ratio, "input_kinetic_power_w": 0.0 * ratio}


#: the phases of an :class:`AutomaticGearbox`: in a gear, handing the torque over, changing the speed
ENGAGED, TORQUE_PHASE, INERTIA_PHASE = 0.0, 1.0, 2.0


class AutomaticGearboxParams(GearboxParams):
    torque_phase_s: float = param(0.15, doc="time in which a shift hands the torque from one gear's clutch to the "
                                  "other's (illustrative)", gt=0.0)
    inertia_phase_s: float = param(0.35, doc="time in which a shift brings the input's speed to the new gear's "
                                   "(illustrative)", gt=0.0)


class AutomaticGearbox(Gearbox):
    """A gearbox whose clutches shift it (a planetary automatic), in a torque phase and an inertia
    phase (:mod:`enginelab.physics.driveline`). A new gear from the controller starts a shift: an
    upshift under drive (or a downshift on the overrun) first hands the input torque over to the
    new gear in ``torque_phase_s`` (the output torque falls to the new gear's), then lets the
    input shaft turn free (``input_speed_rad_s``, a state) while a clutch slips and brings its
    speed to the new gear's at a steady rate in ``inertia_phase_s``; a downshift under drive does
    the same the other way round. The input is synchronous with the new gear at a located event.
    The heat of the slipping clutches is part of the gearbox's loss. A gear the controller asks
    for during a shift waits until the shift is over."""

    Params = AutomaticGearboxParams
    states = ("input_speed_rad_s",)
    discrete_states = ("from_gear_count", "to_gear_count", "shift_phase_count", "torque_first_frac", "phase_start_s",
                       "sync_rate_rad_s2")
    outputs = (*Gearbox.outputs, "shift_phase_count")
    events = {"synchronous": "falling"}

    def initial_state(self, p):
        return {"input_speed_rad_s": 0.0}

    def initial_discrete_state(self, p):
        return {"from_gear_count": 0.0, "to_gear_count": 0.0, "shift_phase_count": ENGAGED, "torque_first_frac": 1.0,
                "phase_start_s": 0.0, "sync_rate_rad_s2": 0.0}

    def _ratios(self, x, u, p):
        """The old gear's ratio and the new one's (the controller's gear before the first update)."""
        def gear(name):
            return jnp.where(x[name] >= 1.0, x[name], u["gear_count"])
        return self.overall_ratio(gear("from_gear_count"), p), self.overall_ratio(gear("to_gear_count"), p)

    def _locked_ratio(self, x, u, p):
        """The ratio of the gear the input is locked to: the old one in a torque phase before the
        inertia phase, the new one otherwise."""
        old, new = self._ratios(x, u, p)
        before = (x["shift_phase_count"] == TORQUE_PHASE) & (x["torque_first_frac"] > 0.5)
        return jnp.where(before, old, new)

    def _synchronism_rad_s(self, x, u, p):
        """How far the input's speed has yet to go to the new gear's, positive while it is on its way."""
        old, new = self._ratios(x, u, p)
        return (x["input_speed_rad_s"] - new * u["output_speed_rad_s"]) * jnp.sign(old - new)

    def output(self, time_s, x, u, p):
        old, new = self._ratios(x, u, p)
        phase, torque = x["shift_phase_count"], u["input_torque_nm"]
        handed_over = jnp.clip((time_s - x["phase_start_s"]) / p.torque_phase_s, 0.0, 1.0)
        _, slipping = driveline.inertia_phase_torques_nm(torque, p.input_inertia_kg_m2, x["sync_rate_rad_s2"], old, new)
        through = jnp.where(phase == INERTIA_PHASE, slipping, torque * jnp.where(
            phase == TORQUE_PHASE, driveline.handover_ratio(old, new, handed_over), new))
        free = phase == INERTIA_PHASE
        locked = self._locked_ratio(x, u, p)
        return {"input_speed_rad_s": jnp.where(free, x["input_speed_rad_s"], locked * u["output_speed_rad_s"]),
                "output_torque_nm": driveline.with_efficiency_nm(through, p.efficiency_frac),
                "overall_ratio": self.overall_ratio(u["gear_count"], p),
                "reflected_inertia_kg_m2": jnp.where(free, 0.0, p.input_inertia_kg_m2 * locked ** 2),
                "shift_phase_count": phase,
                "input_kinetic_energy_j": jnp.where(free, 0.5 * p.input_inertia_kg_m2 * x["input_speed_rad_s"] ** 2,
                                                    0.0),
                "input_kinetic_power_w": jnp.where(free, p.input_inertia_kg_m2 * x["input_speed_rad_s"]
                                                   * x["sync_rate_rad_s2"], 0.0)}

    def rhs(self, time_s, x, u, p):
        return {"input_speed_rad_s": jnp.where(x["shift_phase_count"] == INERTIA_PHASE, x["sync_rate_rad_s2"], 0.0)}

    def _transition(self, time_s, x, d, u, p, start, handed_over, synchronous):
        """The states after a shift begins (``start``), its torque phase ends or its input reaches
        the new gear's speed. A shift begins with the torque phase, or with the inertia phase when
        the power flows the other way (a downshift under drive, an upshift on the overrun); the
        inertia phase lets the input go at the old gear's speed, to reach the new gear's in
        ``inertia_phase_s``. (Written field by field: this runs after every step.)"""
        upshift = u["gear_count"] > d["to_gear_count"]
        torque_first = jnp.where(start, upshift == (u["input_torque_nm"] >= 0.0), d["torque_first_frac"] > 0.5)
        to_gear = jnp.where(start, u["gear_count"], d["to_gear_count"])
        in_new_gear = (handed_over & ~torque_first) | (synchronous & torque_first)
        from_gear = jnp.where(start | in_new_gear, d["to_gear_count"], d["from_gear_count"])
        freed = (start & ~torque_first) | (handed_over & torque_first)
        phase = jnp.where(freed, INERTIA_PHASE, jnp.where(start | synchronous, TORQUE_PHASE, d["shift_phase_count"]))
        phase = jnp.where(in_new_gear, ENGAGED, phase)
        old, new = self.overall_ratio(from_gear, p), self.overall_ratio(to_gear, p)
        speed = u["output_speed_rad_s"]
        return ({"input_speed_rad_s": jnp.where(freed, old * speed, x["input_speed_rad_s"])},
                {"from_gear_count": from_gear, "to_gear_count": to_gear, "shift_phase_count": phase,
                 "torque_first_frac": jnp.where(torque_first, 1.0, 0.0),
                 "phase_start_s": jnp.where(start | handed_over | synchronous, time_s, d["phase_start_s"]),
                 "sync_rate_rad_s2": jnp.where(freed, (new - old) * speed / p.inertia_phase_s, d["sync_rate_rad_s2"])})

    def update(self, time_s, x, d, u, p):
        """Each step: a shift begun, or its phase ended (the inertia phase also when its event was
        missed, or after twice its time: the input then jumps to the new gear's speed)."""
        first = d["to_gear_count"] < 1.0  # the controller's first gear is taken as it is
        d = {**d, "from_gear_count": jnp.where(first, u["gear_count"], d["from_gear_count"]),
             "to_gear_count": jnp.where(first, u["gear_count"], d["to_gear_count"])}
        phase, elapsed = d["shift_phase_count"], time_s - d["phase_start_s"]
        synchronous = (self._synchronism_rad_s({**x, **d}, u, p) <= 0.0) | (elapsed >= 2.0 * p.inertia_phase_s)
        return self._transition(time_s, x, d, u, p, start=(phase == ENGAGED) & (u["gear_count"] != d["to_gear_count"]),
                                handed_over=(phase == TORQUE_PHASE) & (elapsed >= p.torque_phase_s),
                                synchronous=(phase == INERTIA_PHASE) & synchronous)

    def event_conditions(self, time_s, x, u, p):
        free = x["shift_phase_count"] == INERTIA_PHASE
        return {"synchronous": jnp.where(free, self._synchronism_rad_s(x, u, p), 1.0)}

    def on_event(self, name, time_s, x, d, u, p):
        return self._transition(time_s, x, d, u, p, start=False, handed_over=False, synchronous=True)
