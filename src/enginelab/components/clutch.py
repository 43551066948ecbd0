"""Friction clutch: slipping, or locked as a torsional damper (:class:`FrictionClutch`)."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param


class FrictionClutchParams(Params):
    capacity_nm: float = param(400.0, doc="torque the clutch carries fully applied", gt=0.0)
    damper_stiffness_nm_rad: float = param(1000.0, doc="torsional damper of the locked clutch: stiffness", gt=0.0)
    damper_damping_nm_s: float = param(8.0, doc="torsional damper of the locked clutch: damping", ge=0.0)


class FrictionClutch(Component):
    """A friction clutch between a driving shaft (``input_speed_rad_s``) and a driven one
    (``output_speed_rad_s``), applied by ``command_frac`` (0 open, 1 fully applied).

    While it slips it carries ``command_frac`` × its capacity against the slip (Coulomb friction),
    the slip's direction being a discrete state so that the torque is smooth within a step. It
    locks (a located event) when the slip crosses zero with the clutch applied, and is then a
    torsional damper, stiffness and damping on the twist between its two sides (the clutch disc's
    damper springs). It unlocks (an event) when the damper's torque
    exceeds the applied capacity, or at once when the command is released. ``torque_nm`` loads the
    driving shaft and drives the driven one."""

    Params = FrictionClutchParams
    states = ("twist_rad",)
    discrete_states = ("locked_frac", "slip_direction_ratio")
    inputs = ("input_speed_rad_s", "output_speed_rad_s", "command_frac")
    outputs = ("torque_nm", "slip_speed_rad_s", "locked_frac", "capacity_nm")
    feedthrough = {name: ("input_speed_rad_s", "output_speed_rad_s", "command_frac")
                   for name in ("torque_nm", "slip_speed_rad_s")}
    events = {"lock": "either", "unlock": "falling"}
    #: the names of the driving and driven speeds and of the command among the inputs
    _driving, _driven, _command = "input_speed_rad_s", "output_speed_rad_s", "command_frac"

    def initial_state(self, p):
        return {"twist_rad": 0.0}

    def initial_discrete_state(self, p):
        return {"locked_frac": 0.0, "slip_direction_ratio": 1.0}

    def _slip_rad_s(self, u):
        return u[self._driving] - u[self._driven]

    def _clutch_torque_nm(self, x, u, p):
        damper = p.damper_stiffness_nm_rad * x["twist_rad"] + p.damper_damping_nm_s * self._slip_rad_s(u)
        slipping = x["slip_direction_ratio"] * u[self._command] * p.capacity_nm
        return jnp.where(x["locked_frac"] > 0.5, damper, slipping)

    def rhs(self, time_s, x, u, p):
        return {"twist_rad": jnp.where(x["locked_frac"] > 0.5, self._slip_rad_s(u), 0.0)}

    def output(self, time_s, x, u, p):
        return {"torque_nm": self._clutch_torque_nm(x, u, p), "slip_speed_rad_s": self._slip_rad_s(u),
                "locked_frac": x["locked_frac"], "capacity_nm": p.capacity_nm + 0.0 * x["locked_frac"]}

    def event_conditions(self, time_s, x, u, p):
        applied = u[self._command] > 0.0
        locked = x["locked_frac"] > 0.5
        capacity = u[self._command] * p.capacity_nm
        return {"lock": jnp.where(applied & ~locked, self._slip_rad_s(u), 1.0),
                "unlock": jnp.where(locked, capacity - jnp.abs(self._clutch_torque_nm(x, u, p)), 1.0)}

    def on_event(self, name, time_s, x, d, u, p):
        if name == "lock":
            return ({**x, "twist_rad": jnp.zeros_like(x["twist_rad"])},
                    {**d, "locked_frac": jnp.ones_like(d["locked_frac"])})
        direction = jnp.sign(self._clutch_torque_nm({**x, **d}, u, p))  # the slip starts the way the torque pushed
        return x, {"locked_frac": jnp.zeros_like(d["locked_frac"]), "slip_direction_ratio": direction}

    def update(self, time_s, x, d, u, p):
        """A released command opens a locked clutch; a clutch released follows the slip's direction."""
        locked = jnp.where(u[self._command] > 0.0, d["locked_frac"], 0.0)
        slip = self._slip_rad_s(u)
        released = (u[self._command] <= 0.0) & (slip != 0.0)
        return x, {"locked_frac": locked,
                   "slip_direction_ratio": jnp.where(released, jnp.sign(slip), d["slip_direction_ratio"])}
