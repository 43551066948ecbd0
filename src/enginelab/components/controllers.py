"""A linear speed controller and the electronic throttle it drives, for closed-loop runs of an
engine with a designed controller (PI, H-infinity or any state-space controller; see
:mod:`enginelab.control.speed_control`). The equations are in :mod:`enginelab.physics.control_loops`."""

from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

from ..core.component import Component
from ..errors import Problem
from ..params import Params, param
from ..physics import control_loops


class ThrottleActuatorParams(Params):
    time_constant_s: float = param(0.02, doc="time constant τ of the throttle's position loop (illustrative)",
                                   gt=0.0)
    max_rate_rad_s: float = param(10.0, doc="fastest plate movement (illustrative: about 80° in 0.14 s)", gt=0.0)
    min_angle_rad: float = param(math.radians(7.0), doc="closed end of the plate's travel", ge=0.0)
    max_angle_rad: float = param(math.pi / 2.0, doc="open end of the plate's travel", gt=0.0)
    initial_angle_rad: float = param(0.35, doc="plate angle at t = 0", ge=0.0)

    def check(self):
        if np.any(np.asarray(self.max_angle_rad) <= np.asarray(self.min_angle_rad)):
            return [Problem("max_angle_rad", self.max_angle_rad, f"must exceed min_angle_rad = {self.min_angle_rad}")]
        return []


class ThrottleActuator(Component):
    """An electronic throttle: its plate follows the command within its travel and rate limits
    (a first-order lag). It reports, besides its angle, its limitation: the angle less that of the
    same lag without limits, a second state, zero whenever no limit acts; a controller's
    anti-windup reads it."""

    Params = ThrottleActuatorParams
    states = ("angle_rad", "free_angle_rad")
    inputs = ("command_rad",)
    outputs = ("angle_rad", "limitation_rad")
    feedthrough = False

    def initial_state(self, p):
        return {"angle_rad": p.initial_angle_rad, "free_angle_rad": p.initial_angle_rad}

    def rhs(self, time_s, x, u, p):
        return {"angle_rad": control_loops.limited_lag_rate(x["angle_rad"], u["command_rad"], p.time_constant_s,
                                                            p.min_angle_rad, p.max_angle_rad, p.max_rate_rad_s),
                "free_angle_rad": control_loops.limited_lag_rate(x["free_angle_rad"], u["command_rad"],
                                                                 p.time_constant_s, -jnp.inf, jnp.inf, jnp.inf)}

    def output(self, time_s, x, u, p):
        return {"angle_rad": x["angle_rad"], "limitation_rad": x["angle_rad"] - x["free_angle_rad"]}


class SpeedControllerParams(Params):
    """x' = A x + B e + L w, u = u_0 + C x + D e from the speed error e = ω_set - ω (rad/s) to
    the throttle command u (rad); w is the throttle's limitation. The default is a PI controller
    (K_p = 0.004 s, T_i = 0.5 s: x = ∫e dt, C = K_p/T_i, D = K_p) with back-calculation L = 1/(C T_t),
    T_t = 0.2 s."""

    state_matrix_per_s: tuple = param(((0.0,),), doc="A (n × n)")
    error_gain_ratio: tuple = param((1.0,), doc="B (n), the states' rates per unit speed error")
    output_gain_ratio: tuple = param((0.008,), doc="C (n), the command per unit state")
    feedthrough_s: float = param(0.004, doc="D, the command per unit speed error")
    antiwindup_gain_per_s: tuple = param((625.0,), doc="L (n), the states' rates per unit limitation; A - L C stable")
    operating_command_rad: float = param(0.35, doc="u_0, the command at zero state and error")
    initial_state_rad: tuple = param((0.0,), doc="x at t = 0")

    def check(self):
        n = np.shape(self.state_matrix_per_s)[-1] if np.ndim(self.state_matrix_per_s) else 0
        problems = [] if np.ndim(self.state_matrix_per_s) == 2 and np.shape(self.state_matrix_per_s)[0] == n else [
            Problem("state_matrix_per_s", np.shape(self.state_matrix_per_s), "must be square (n × n)")]
        problems += [Problem(name, np.shape(getattr(self, name)), f"must have n = {n} entries, as A has rows")
                     for name in ("error_gain_ratio", "output_gain_ratio", "antiwindup_gain_per_s",
                                  "initial_state_rad") if np.shape(getattr(self, name)) != (n,)]
        return problems


class SpeedController(Component):
    """A linear speed controller of ``order`` states (see :class:`SpeedControllerParams`). Built
    with ``sample_period_s`` it is the controller sampled by a zero-order hold (an ECU task): its
    states are discrete, stepped every period, and its command is held between samples."""

    Params = SpeedControllerParams
    states = ("state_rad",)
    inputs = ("set_speed_rad_s", "speed_rad_s", "limitation_rad")
    outputs = ("command_rad",)
    feedthrough = {"command_rad": ("set_speed_rad_s", "speed_rad_s")}
    shapes = {"state_rad": (1,)}

    def __init__(self, name: str, order: int = 1, sample_period_s: float | None = None):
        super().__init__(name, sample_period_s)
        self.order = order
        self.shapes = {"state_rad": (order,)}
        if sample_period_s is not None:
            self.states, self.discrete_states, self.feedthrough = (), ("state_rad", "command_rad"), False

    @staticmethod
    def _matrices(p):
        a = jnp.asarray(p.state_matrix_per_s)
        return a, jnp.stack([jnp.asarray(p.error_gain_ratio), jnp.asarray(p.antiwindup_gain_per_s)], axis=1)

    @staticmethod
    def _command(x, error, p):
        return p.operating_command_rad + jnp.einsum("i...,i...->...", jnp.asarray(p.output_gain_ratio), x) + \
            p.feedthrough_s * error

    def initial_state(self, p):
        return {} if self.sample_period_s is not None else {"state_rad": jnp.asarray(p.initial_state_rad)}

    def initial_discrete_state(self, p):
        if self.sample_period_s is None:
            return {}
        x = jnp.asarray(p.initial_state_rad)
        return {"state_rad": x, "command_rad": self._command(x, 0.0, p)}

    def rhs(self, time_s, x, u, p):
        if self.sample_period_s is not None:
            return {}
        a, b = self._matrices(p)
        error = u["set_speed_rad_s"] - u["speed_rad_s"]
        return {"state_rad": control_loops.linear_combination(a, b, x["state_rad"],
                                                            jnp.stack([error, u["limitation_rad"]]))}

    def update(self, time_s, x, d, u, p):
        if self.sample_period_s is None:
            return x, d
        a, b = control_loops.zero_order_hold(*self._matrices(p), self.sample_period_s)
        error = u["set_speed_rad_s"] - u["speed_rad_s"]
        state = control_loops.linear_combination(a, b, d["state_rad"], jnp.stack([error, u["limitation_rad"]]))
        return x, {"state_rad": state, "command_rad": self._command(d["state_rad"], error, p)}

    def output(self, time_s, x, u, p):
        if self.sample_period_s is not None:
            return {"command_rad": x["command_rad"]}
        return {"command_rad": self._command(x["state_rad"], u["set_speed_rad_s"] - u["speed_rad_s"], p)}
